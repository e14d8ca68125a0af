//! N gait environments stepped in parallel, with auto-reset and episode
//! statistics. Each environment owns its world and RNG, so results do not
//! depend on the thread count.

use std::sync::Arc;

use super::config::EnvConfig;
use super::gait_env::{EndReason, EnvError, GaitEnv, Step, TrajectoryGenerator};
use super::observation::OBS_DIM;
use super::reward::RewardTerms;
use crate::robot::A1;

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

pub struct VecEnv {
    envs: Vec<GaitEnv>,
    trackers: Vec<Tracker>,
    threads: usize,
}

/// Seed of environment `i` from a run seed (SplitMix64 of both).
pub fn env_seed(seed: u64, i: usize) -> u64 {
    let mut z = seed.wrapping_add(0x9E37_79B9_7F4A_7C15u64.wrapping_mul(i as u64 + 1));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl VecEnv {
    /// `n` environments of one config; worlds are built one after the other
    /// (Bullet's few global settings are written at world creation).
    pub fn new(config: &EnvConfig, n: usize, seed: u64, threads: usize) -> Result<Self, EnvError> {
        let a1 = Arc::new(
            A1::from_urdf(&config.sim.urdf).map_err(|source| EnvError::Sim {
                env: 0,
                step: 0,
                source,
            })?,
        );
        let envs = (0..n)
            .map(|i| GaitEnv::new(config.clone(), a1.clone(), env_seed(seed, i), i))
            .collect::<Result<Vec<_>, _>>()?;
        let trackers = (0..n)
            .map(|_| Tracker {
                episode_return: 0.0,
                terms: RewardTerms::default(),
                start_x: 0.0,
            })
            .collect();
        Ok(Self {
            envs,
            trackers,
            threads: threads.max(1),
        })
    }

    pub fn len(&self) -> usize {
        self.envs.len()
    }

    pub fn is_empty(&self) -> bool {
        self.envs.is_empty()
    }

    pub fn envs(&self) -> &[GaitEnv] {
        &self.envs
    }

    pub fn set_threads(&mut self, threads: usize) {
        self.threads = threads.max(1);
    }

    pub fn set_generator(&mut self, generator: Option<Arc<dyn TrajectoryGenerator>>) {
        for env in &mut self.envs {
            env.set_generator(generator.clone());
        }
    }

    pub fn reset(&mut self) -> Result<Vec<[f64; OBS_DIM]>, EnvError> {
        let mut out = Vec::with_capacity(self.envs.len());
        for (env, t) in self.envs.iter_mut().zip(&mut self.trackers) {
            out.push(env.reset()?);
            *t = Tracker {
                episode_return: 0.0,
                terms: RewardTerms::default(),
                start_x: env.state().base.position[0],
            };
        }
        Ok(out)
    }

    /// Steps every environment with its action (row i of `actions`).
    pub fn step(&mut self, actions: &[[f64; 12]]) -> Result<VecStep, EnvError> {
        if actions.len() != self.envs.len() {
            return Err(EnvError::Config(format!(
                "{} actions for {} environments",
                actions.len(),
                self.envs.len()
            )));
        }
        let chunk = self.envs.len().div_ceil(self.threads).max(1);
        let mut results: Vec<Result<Outcome, EnvError>> = Vec::with_capacity(self.envs.len());
        if self.threads == 1 || self.envs.len() == 1 {
            results = step_all(&mut self.envs, actions);
        } else {
            std::thread::scope(|scope| {
                let handles: Vec<_> = self
                    .envs
                    .chunks_mut(chunk)
                    .zip(actions.chunks(chunk))
                    .map(|(envs, acts)| scope.spawn(move || step_all(envs, acts)))
                    .collect();
                for h in handles {
                    results.extend(h.join().expect("environment thread panicked"));
                }
            });
        }
        let mut out = VecStep::default();
        let dt = self.envs.first().map(|e| e.control_dt()).unwrap_or(1.0);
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

fn step_all(envs: &mut [GaitEnv], actions: &[[f64; 12]]) -> Vec<Result<Outcome, EnvError>> {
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
