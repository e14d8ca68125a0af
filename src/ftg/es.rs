//! The evolution strategy over the trajectory space (paper sec. 1.4): each
//! iteration adds Gaussian noise to the key points, scores each sampled
//! trajectory by an episode return in `GaitEnv` under a given residual
//! policy, and keeps the best; it is adopted only when it beats the current
//! trajectory. PI^BB reward-weighted averaging (Thor et al.) is an option.
//!
//! Every evaluation runs in a freshly built world, so a score depends only on
//! the trajectory, the policy and the seed, never on which thread ran it.

use crate::robot::MOTORS;
use std::sync::{Arc, Mutex};

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::Ftg;
use super::{FtgError, PolicyError};
use crate::env::{EnvConfig, GaitEnv, Start, OBS_DIM};
use crate::rl::nn::rand_distr_normal;
use crate::robot::Quadruped;

/// How a generation's samples update the trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EsMethod {
    /// The paper: keep the best sample if it beats the current trajectory.
    Best,
    /// PI^BB: theta += sum_k p_k eps_k, p_k ~ exp(h (F_k - F_min)/(F_max - F_min)).
    Pibb,
    /// No selection: the first sample is adopted whatever it scores, so
    /// the generator drifts as much as the ES moves it but at random (issue
    /// 26's control for the non-stationarity: a moving generator without
    /// the ES's choice). The samples are still scored and logged.
    Random,
}

/// ES settings. Defaults: the paper's 50 samples an iteration; noise as
/// ETG-RL (sigma 0.02 decaying x0.99 to 0.005).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EsConfig {
    pub method: EsMethod,
    pub population: usize,
    /// Noise std on each key-point coordinate, m.
    pub sigma: f64,
    pub sigma_decay: f64,
    pub sigma_min: f64,
    /// PI^BB's h (Thor et al.: 10).
    pub pibb_h: f64,
    /// Control steps an evaluation episode (paper: 600; ETG-RL: 400).
    pub episode_steps: usize,
    /// Worker threads for evaluations (inside an experiment, the job's
    /// threads instead; the numbers do not depend on it).
    pub threads: usize,
    /// Starts each candidate (and the current generator) is scored on, its
    /// score the mean return (paper and ETG-RL: 1, one episode). More than
    /// one keeps a candidate that only suits one start from being adopted.
    #[serde(default = "one")]
    pub starts: usize,
    /// `best` adopts a sample only when it beats the current generator by
    /// this share of the current score's magnitude (issue 26's remedy;
    /// paper and ETG-RL: 0, any improvement).
    #[serde(default, skip_serializing_if = "crate::io::is_default")]
    pub margin: f64,
}

fn one() -> usize {
    1
}

impl Default for EsConfig {
    fn default() -> Self {
        Self {
            method: EsMethod::Best,
            population: 50,
            sigma: 0.02,
            sigma_decay: 0.99,
            sigma_min: 0.005,
            pibb_h: 10.0,
            episode_steps: 600,
            threads: 2,
            starts: 1,
            margin: 0.0,
        }
    }
}

/// A residual policy: observation to action in [-1, 1]^12, given the
/// episode's own random stream (a stochastic policy samples from it; a
/// deterministic one ignores it); an error (a network failure) ends the ES
/// phase.
pub type Policy<'a> =
    &'a (dyn Fn(&[f64; OBS_DIM], &mut ChaCha8Rng) -> Result<[f64; MOTORS], PolicyError> + Sync);

fn not_run() -> FtgError {
    FtgError::Es("an evaluation did not run".into())
}

/// The zero residual: the FTG alone.
pub fn zero_policy(_: &[f64; OBS_DIM], _: &mut ChaCha8Rng) -> Result<[f64; MOTORS], PolicyError> {
    Ok([0.0; 12])
}

/// An ES episode step by step: what a learner needs to learn from it.
#[derive(Debug, Clone, Default)]
pub struct EsEpisode {
    pub obs: Vec<[f64; OBS_DIM]>,
    pub actions: Vec<[f64; MOTORS]>,
    pub rewards: Vec<f64>,
    pub terminated: bool,
    pub final_obs: Vec<f64>,
}

/// The outcome of one evaluation episode.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Evaluation {
    pub episode_return: f64,
    pub steps: usize,
    pub fell: bool,
    pub distance: f64,
}

/// Runs one episode of `steps` control steps (or until a fall) with the FTG
/// and the residual policy, in a fresh world, from the nominal start.
pub fn evaluate(
    env_config: &EnvConfig,
    a1: &Arc<Quadruped>,
    ftg: &Ftg,
    policy: Policy,
    steps: usize,
) -> Result<Evaluation, FtgError> {
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    evaluate_from(
        env_config,
        a1,
        ftg,
        policy,
        steps,
        &Start::nominal(),
        &mut rng,
    )
    .map(|r| r.0)
}

/// `evaluate` from a given start with the episode's random stream; also
/// returns the episode step by step.
pub fn evaluate_from(
    env_config: &EnvConfig,
    a1: &Arc<Quadruped>,
    ftg: &Ftg,
    policy: Policy,
    steps: usize,
    start: &Start,
    rng: &mut ChaCha8Rng,
) -> Result<(Evaluation, EsEpisode), FtgError> {
    let mut config = env_config.clone();
    config.episode_steps = steps;
    let mut env = GaitEnv::new(config, a1.clone(), 0, 0)?;
    env.set_generator(Some(Arc::new(ftg.clone())));
    let mut obs = env.reset_from(start)?;
    let start_x = env.state().base.position[0];
    let mut ret = 0.0;
    let mut episode = EsEpisode::default();
    let mut ended = (steps, false);
    for k in 1..=steps {
        let action = policy(&obs, rng).map_err(FtgError::Policy)?;
        let s = env.step(&action)?;
        ret += s.reward;
        episode.obs.push(obs);
        episode.actions.push(action);
        episode.rewards.push(s.reward);
        obs = s.obs;
        if s.terminated || s.truncated {
            ended = (k, s.terminated);
            break;
        }
    }
    episode.terminated = ended.1;
    episode.final_obs = obs.to_vec();
    Ok((
        Evaluation {
            episode_return: ret,
            steps: ended.0,
            fell: ended.1,
            distance: env.state().base.position[0] - start_x,
        },
        episode,
    ))
}

/// Progress of one ES iteration.
#[derive(Debug, Clone, Serialize)]
pub struct EsIteration {
    pub iteration: usize,
    pub best_sample: f64,
    pub mean_sample: f64,
    pub current: f64,
    pub sigma: f64,
    pub adopted: bool,
    /// Environment steps spent in this iteration's evaluations.
    pub env_steps: usize,
}

/// The ES state: key-point offsets from the prior, current score, noise.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Es {
    pub config: EsConfig,
    /// Offsets (x, z) of each key point from the prior key points.
    pub theta: Vec<[f64; 2]>,
    pub sigma: f64,
    pub iteration: usize,
    pub rng: ChaCha8Rng,
    /// Total environment steps spent in evaluations.
    pub env_steps: u64,
    /// Seed of the candidates' episode streams (a stochastic policy's
    /// sampling), apart from `rng`.
    #[serde(default)]
    pub rollout_seed: u64,
}

impl Es {
    pub fn new(config: EsConfig, key_points: usize, seed: u64) -> Self {
        Self {
            sigma: config.sigma,
            config,
            theta: vec![[0.0; 2]; key_points],
            iteration: 0,
            rng: ChaCha8Rng::seed_from_u64(seed),
            env_steps: 0,
            rollout_seed: seed ^ 0x524F_4C4C_4F55_5453, // "ROLLOUTS"
        }
    }

    /// The generator of offsets `theta` on the base generator's prior points.
    pub fn generator(base: &Ftg, theta: &[[f64; 2]]) -> Result<Ftg, FtgError> {
        let points: Vec<[f64; 2]> = base
            .config
            .key_points
            .iter()
            .zip(theta)
            .map(|(p, d)| [p[0] + d[0], p[1] + d[1]])
            .collect();
        Ftg::fit_points(base.config.clone(), &points)
    }

    /// Scores generators in parallel, each on every one of `starts`: the
    /// mean return (steps summed, a fall on any start is a fall), and the
    /// episode of the first start; results in input order.
    fn score_all(
        &self,
        env: &EnvConfig,
        a1: &Arc<Quadruped>,
        ftgs: &[Ftg],
        policy: Policy,
        starts: &[Start],
    ) -> Result<Vec<(Evaluation, EsEpisode)>, FtgError> {
        let steps = self.config.episode_steps;
        let runs = ftgs.len() * starts.len();
        type Scored = Option<Result<(Evaluation, EsEpisode), FtgError>>;
        let results: Mutex<Vec<Scored>> = Mutex::new((0..runs).map(|_| None).collect());
        let next = std::sync::atomic::AtomicUsize::new(0);
        std::thread::scope(|scope| {
            for _ in 0..self.config.threads.max(1).min(runs.max(1)) {
                scope.spawn(|| loop {
                    let r = next.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                    if r >= runs {
                        break;
                    }
                    let (k, j) = (r / starts.len(), r % starts.len());
                    // Candidate k's own stream on start j: the same whichever
                    // thread runs it (start 0's as with a single start).
                    let mut rng = ChaCha8Rng::seed_from_u64(
                        self.rollout_seed ^ (self.iteration as u64).wrapping_mul(0x9E37_79B9),
                    );
                    rng.set_stream(k as u64 | (j as u64) << 32);
                    let out = evaluate_from(env, a1, &ftgs[k], policy, steps, &starts[j], &mut rng);
                    results.lock().unwrap_or_else(|p| p.into_inner())[r] = Some(out);
                });
            }
        });
        let mut flat = results
            .into_inner()
            .unwrap_or_else(|p| p.into_inner())
            .into_iter()
            .map(|r| r.unwrap_or_else(|| Err(not_run())));
        let mut out = Vec::with_capacity(ftgs.len());
        for _ in 0..ftgs.len() {
            let (mut score, episode) = flat.next().ok_or_else(not_run)??;
            for _ in 1..starts.len() {
                let (e, _) = flat.next().ok_or_else(not_run)??;
                score.episode_return += e.episode_return;
                score.steps += e.steps;
                score.fell |= e.fell;
                score.distance += e.distance;
            }
            if starts.len() > 1 {
                score.episode_return /= starts.len() as f64;
                score.distance /= starts.len() as f64;
            }
            out.push((score, episode));
        }
        Ok(out)
    }

    /// One iteration: samples, scores, update. `base` carries the config and
    /// prior key points; every candidate and the current trajectory are
    /// scored from the same `starts` (`config.starts` of them; the trainer
    /// draws them from the ES's own seed stream, never the held-out
    /// evaluation's); returns the (possibly new) current generator, and the
    /// episode (on the first start) that scored it (`None` for PI^BB, whose
    /// new trajectory no candidate rolled).
    pub fn iterate(
        &mut self,
        base: &Ftg,
        env: &EnvConfig,
        a1: &Arc<Quadruped>,
        policy: Policy,
        starts: &[Start],
    ) -> Result<(Ftg, EsIteration, Option<EsEpisode>), FtgError> {
        if starts.is_empty() {
            return Err(FtgError::Es("the ES needs at least one start".into()));
        }
        let eps = self.perturbations();
        let mut candidates = vec![Self::generator(base, &self.theta)?];
        for e in &eps {
            let theta: Vec<[f64; 2]> = self
                .theta
                .iter()
                .zip(e)
                .map(|(t, d)| [t[0] + d[0], t[1] + d[1]])
                .collect();
            candidates.push(Self::generator(base, &theta)?);
        }
        let (scores, mut episodes): (Vec<Evaluation>, Vec<EsEpisode>) = self
            .score_all(env, a1, &candidates, policy, starts)?
            .into_iter()
            .unzip();
        let used: usize = scores.iter().map(|s| s.steps).sum();
        self.env_steps += used as u64;
        let current = scores[0].episode_return;
        let samples: Vec<f64> = scores[1..].iter().map(|s| s.episode_return).collect();
        let (best_i, best) =
            samples
                .iter()
                .copied()
                .enumerate()
                .fold(
                    (0, f64::NEG_INFINITY),
                    |a, (i, v)| if v > a.1 { (i, v) } else { a },
                );
        let (adopted, winner) = self.update(&eps, &samples, (best_i, best), current);
        self.sigma = (self.sigma * self.config.sigma_decay).max(self.config.sigma_min);
        self.iteration += 1;
        let report = EsIteration {
            iteration: self.iteration,
            best_sample: best,
            mean_sample: samples.iter().sum::<f64>() / samples.len() as f64,
            current,
            sigma: self.sigma,
            adopted,
            env_steps: used,
        };
        let episode = winner.map(|w| std::mem::take(&mut episodes[w]));
        Ok((Self::generator(base, &self.theta)?, report, episode))
    }

    /// The population's offsets from the current key points, `sigma` times
    /// standard normal draws of this ES's stream.
    fn perturbations(&mut self) -> Vec<Vec<[f64; 2]>> {
        let k = self.theta.len();
        let n = self.config.population.max(1);
        (0..n)
            .map(|_| {
                let z = rand_distr_normal(&mut self.rng, 2 * k);
                (0..k)
                    .map(|i| [z[2 * i] * self.sigma, z[2 * i + 1] * self.sigma])
                    .collect()
            })
            .collect()
    }

    /// The method's step on `theta` from the samples' returns (`best`: the
    /// best sample's index and return); returns whether the key points
    /// moved, and the candidate whose episode scored the new trajectory
    /// (0: the current one; `None` for PI^BB, whose new trajectory no
    /// candidate rolled).
    fn update(
        &mut self,
        eps: &[Vec<[f64; 2]>],
        samples: &[f64],
        (best_i, best): (usize, f64),
        current: f64,
    ) -> (bool, Option<usize>) {
        let mut step = |e: &[[f64; 2]], w: f64| {
            for (t, d) in self.theta.iter_mut().zip(e) {
                t[0] += w * d[0];
                t[1] += w * d[1];
            }
        };
        match self.config.method {
            EsMethod::Best => {
                if best > current + self.config.margin * current.abs() {
                    step(&eps[best_i], 1.0);
                    (true, Some(best_i + 1))
                } else {
                    (false, Some(0))
                }
            }
            EsMethod::Random => {
                step(&eps[0], 1.0);
                (true, Some(1))
            }
            EsMethod::Pibb => {
                let (lo, hi) = samples
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |a, &v| {
                        (a.0.min(v), a.1.max(v))
                    });
                let span = (hi - lo).max(1e-12);
                let w: Vec<f64> = samples
                    .iter()
                    .map(|&f| (self.config.pibb_h * (f - lo) / span).exp())
                    .collect();
                let total: f64 = w.iter().sum();
                for (wk, e) in w.iter().zip(eps) {
                    step(e, wk / total);
                }
                (true, None)
            }
        }
    }
}
