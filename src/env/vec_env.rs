//! N gait environments stepped in parallel, with auto-reset and episode
//! statistics. Each environment owns its world and RNG, so results do not
//! depend on the thread count.

use crate::robot::MOTORS;
use std::sync::{mpsc, Arc, Mutex, MutexGuard};

use super::config::EnvConfig;
use super::gait_env::{EndReason, EnvError, GaitEnv, Step, TrajectoryGenerator};
use super::observation::OBS_DIM;
use super::reward::RewardTerms;
use crate::robot::Quadruped;

/// Statistics of one finished episode.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct EpisodeStats {
    pub env: usize,
    /// Sum of the (scaled) rewards.
    pub episode_return: f64,
    /// Sum of each weighted term (before scaling).
    pub terms: RewardTerms,
    pub length: usize,
    /// Forward (x) displacement of the base, m.
    pub distance: f64,
    /// distance / duration, m/s.
    pub mean_speed: f64,
    pub fell: bool,
    pub end: EndReason,
}

/// One step of all environments. `obs` is after auto-reset; for an
/// environment whose episode ended, `final_obs` holds the last observation
/// of that episode (learners bootstrap from it on truncation).
#[derive(Debug, Clone, Default)]
pub struct VecStep {
    pub obs: Vec<[f64; OBS_DIM]>,
    pub rewards: Vec<f64>,
    pub terminated: Vec<bool>,
    pub truncated: Vec<bool>,
    pub final_obs: Vec<Option<[f64; OBS_DIM]>>,
    pub episodes: Vec<EpisodeStats>,
}

struct Tracker {
    episode_return: f64,
    terms: RewardTerms,
    start_x: f64,
}

type Chunk = Arc<Mutex<Vec<GaitEnv>>>;

/// A long-lived worker stepping one chunk of environments on request.
/// (Threads live as long as the VecEnv: spawning per step costs more than
/// it saves, and Bullet's profiler numbers every new thread.)
struct Worker {
    jobs: mpsc::Sender<Vec<[f64; MOTORS]>>,
    results: mpsc::Receiver<Vec<Result<Outcome, EnvError>>>,
    handle: Option<std::thread::JoinHandle<()>>,
}

impl Drop for Worker {
    fn drop(&mut self) {
        // Closing the job channel ends the worker's loop.
        let (dead, _) = mpsc::channel();
        self.jobs = dead;
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

pub struct VecEnv {
    /// Environments in contiguous chunks; chunk 0 is stepped by the caller's
    /// thread, chunk k > 0 by worker k - 1.
    chunks: Vec<Chunk>,
    workers: Vec<Worker>,
    trackers: Vec<Tracker>,
    n: usize,
    control_dt: f64,
}

/// Seed of environment `i` from a run seed (SplitMix64 of both).
pub fn env_seed(seed: u64, i: usize) -> u64 {
    let mut z = seed.wrapping_add(0x9E37_79B9_7F4A_7C15u64.wrapping_mul(i as u64 + 1));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl VecEnv {
    /// `n` environments of one config on `threads` threads; worlds are built
    /// one after the other (Bullet's few global settings are written at
    /// world creation).
    pub fn new(config: &EnvConfig, n: usize, seed: u64, threads: usize) -> Result<Self, EnvError> {
        let a1 = Arc::new(
            Quadruped::load(&config.sim).map_err(|source| EnvError::Sim {
                env: 0,
                step: 0,
                source,
            })?,
        );
        let mut envs = (0..n)
            .map(|i| GaitEnv::new(config.clone(), a1.clone(), env_seed(seed, i), i))
            .collect::<Result<Vec<_>, _>>()?;
        let trackers = (0..n)
            .map(|_| Tracker {
                episode_return: 0.0,
                terms: RewardTerms::default(),
                start_x: 0.0,
            })
            .collect();
        let threads = threads.clamp(1, n.max(1));
        let per = n.div_ceil(threads).max(1);
        let mut chunks = Vec::new();
        while !envs.is_empty() {
            let rest = envs.split_off(per.min(envs.len()));
            chunks.push(Arc::new(Mutex::new(std::mem::replace(&mut envs, rest))));
        }
        let workers = chunks
            .iter()
            .skip(1)
            .map(|c| spawn_worker(c.clone()))
            .collect();
        Ok(Self {
            chunks,
            workers,
            trackers,
            n,
            control_dt: config.sim.control_dt(),
        })
    }

    pub fn len(&self) -> usize {
        self.n
    }

    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    fn lock(chunk: &Chunk) -> MutexGuard<'_, Vec<GaitEnv>> {
        chunk
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    /// Runs `f` on environment `i`.
    pub fn with_env<R>(&self, i: usize, f: impl FnOnce(&GaitEnv) -> R) -> R {
        let per = Self::lock(&self.chunks[0]).len();
        let guard = Self::lock(&self.chunks[i / per]);
        f(&guard[i % per])
    }

    pub fn set_generator(&mut self, generator: Option<Arc<dyn TrajectoryGenerator>>) {
        for chunk in &self.chunks {
            for env in Self::lock(chunk).iter_mut() {
                env.set_generator(generator.clone());
            }
        }
    }

    pub fn reset(&mut self) -> Result<Vec<[f64; OBS_DIM]>, EnvError> {
        let mut out = Vec::with_capacity(self.n);
        for chunk in &self.chunks {
            for env in Self::lock(chunk).iter_mut() {
                let obs = env.reset()?;
                self.trackers[out.len()] = Tracker {
                    episode_return: 0.0,
                    terms: RewardTerms::default(),
                    start_x: env.state().base.position[0],
                };
                out.push(obs);
            }
        }
        Ok(out)
    }

    /// Steps every environment with its action (row i of `actions`).
    pub fn step(&mut self, actions: &[[f64; MOTORS]]) -> Result<VecStep, EnvError> {
        if actions.len() != self.n {
            return Err(EnvError::Usage(format!(
                "{} actions for {} environments",
                actions.len(),
                self.n
            )));
        }
        let sizes: Vec<usize> = self.chunks.iter().map(|c| Self::lock(c).len()).collect();
        let mut offset = sizes[0];
        for (w, size) in self.workers.iter().zip(&sizes[1..]) {
            w.jobs
                .send(actions[offset..offset + size].to_vec())
                .expect("environment worker is gone");
            offset += size;
        }
        let mut results = step_all(&mut Self::lock(&self.chunks[0]), &actions[..sizes[0]]);
        for w in &self.workers {
            results.extend(w.results.recv().expect("environment worker panicked"));
        }
        let mut out = VecStep::default();
        let dt = self.control_dt;
        for (i, r) in results.into_iter().enumerate() {
            let Outcome { step, ended } = r?;
            let t = &mut self.trackers[i];
            t.episode_return += step.reward;
            t.terms.add(&step.terms);
            out.rewards.push(step.reward);
            out.terminated.push(step.terminated);
            out.truncated.push(step.truncated);
            match ended {
                Some(end) => {
                    let distance = end.final_x - t.start_x;
                    out.episodes.push(EpisodeStats {
                        env: i,
                        episode_return: t.episode_return,
                        terms: t.terms,
                        length: end.length,
                        distance,
                        mean_speed: distance / (end.length as f64 * dt),
                        fell: step.terminated,
                        end: step.end.unwrap_or(EndReason::TimeLimit),
                    });
                    *t = Tracker {
                        episode_return: 0.0,
                        terms: RewardTerms::default(),
                        start_x: end.start_x,
                    };
                    out.final_obs.push(Some(step.obs));
                    out.obs.push(end.reset_obs);
                }
                None => {
                    out.final_obs.push(None);
                    out.obs.push(step.obs);
                }
            }
        }
        Ok(out)
    }
}

fn spawn_worker(chunk: Chunk) -> Worker {
    let (jobs, job_rx) = mpsc::channel::<Vec<[f64; MOTORS]>>();
    let (result_tx, results) = mpsc::channel();
    let handle = std::thread::spawn(move || {
        while let Ok(actions) = job_rx.recv() {
            let mut envs = chunk.lock().unwrap_or_else(|p| p.into_inner());
            if result_tx.send(step_all(&mut envs, &actions)).is_err() {
                break;
            }
        }
    });
    Worker {
        jobs,
        results,
        handle: Some(handle),
    }
}

/// An episode that ended in this step, captured before the auto-reset.
struct Ended {
    length: usize,
    final_x: f64,
    start_x: f64,
    reset_obs: [f64; OBS_DIM],
}

struct Outcome {
    step: Step,
    ended: Option<Ended>,
}

fn step_all(envs: &mut [GaitEnv], actions: &[[f64; MOTORS]]) -> Vec<Result<Outcome, EnvError>> {
    envs.iter_mut()
        .zip(actions)
        .map(|(env, a)| {
            let step = env.step(a)?;
            let ended = if step.terminated || step.truncated {
                let length = env.steps_in_episode();
                let final_x = env.state().base.position[0];
                let reset_obs = env.reset()?;
                Some(Ended {
                    length,
                    final_x,
                    start_x: env.state().base.position[0],
                    reset_obs,
                })
            } else {
                None
            };
            Ok(Outcome { step, ended })
        })
        .collect()
}
