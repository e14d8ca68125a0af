//! `VecEnv` as the learners' `VecEnvironment`: f32 rows, and a reset that
//! rebuilds every world from a seed (so that a resumed run equals an
//! uninterrupted one: nothing of a world's history survives a reset).

use crate::robot::MOTORS;
use std::sync::Arc;

use super::config::EnvConfig;
use super::gait_env::EnvError;
use super::gait_env::TrajectoryGenerator;
use super::observation::OBS_DIM;
use super::vec_env::{EpisodeStats, VecEnv};
use crate::rl::vec_env::{EnvFailure, Transition, VecEnvironment};

pub struct GaitVecEnv {
    config: EnvConfig,
    n: usize,
    threads: usize,
    envs: VecEnv,
    generator: Option<Arc<dyn TrajectoryGenerator>>,
    /// Episodes finished since the caller last drained them.
    pub finished: Vec<EpisodeStats>,
}

impl GaitVecEnv {
    pub fn new(config: EnvConfig, n: usize, threads: usize) -> Result<Self, EnvError> {
        let envs = VecEnv::new(&config, n, 0, threads)?;
        Ok(Self {
            config,
            n,
            threads,
            envs,
            generator: None,
            finished: Vec::new(),
        })
    }

    /// The trajectory generator for every environment (kept across resets).
    pub fn set_generator(&mut self, generator: Option<Arc<dyn TrajectoryGenerator>>) {
        self.generator = generator.clone();
        self.envs.set_generator(generator);
    }

    pub fn config(&self) -> &EnvConfig {
        &self.config
    }
}

fn rows(obs: &[[f64; OBS_DIM]]) -> Vec<f32> {
    obs.iter()
        .flat_map(|o| o.iter().map(|&x| x as f32))
        .collect()
}

impl VecEnvironment for GaitVecEnv {
    fn num_envs(&self) -> usize {
        self.n
    }
    fn obs_dim(&self) -> usize {
        OBS_DIM
    }
    fn action_dim(&self) -> usize {
        12
    }
    fn reset(&mut self, seed: u64) -> Result<Vec<f32>, EnvFailure> {
        self.envs = VecEnv::new(&self.config, self.n, seed, self.threads)?;
        self.envs.set_generator(self.generator.clone());
        Ok(rows(&self.envs.reset()?))
    }
    fn step(&mut self, actions: &[f32]) -> Result<Transition, EnvFailure> {
        if actions.len() != 12 * self.n {
            return Err(Box::new(EnvError::Usage(format!(
                "{} action values for {} environments x 12",
                actions.len(),
                self.n
            ))));
        }
        let acts: Vec<[f64; MOTORS]> = actions
            .chunks_exact(12)
            .map(|c| std::array::from_fn(|j| c[j] as f64))
            .collect();
        let s = self.envs.step(&acts)?;
        let episodes = s
            .episodes
            .iter()
            .map(|e| (e.episode_return, e.length))
            .collect();
        self.finished.extend(s.episodes);
        Ok(Transition {
            obs: rows(&s.obs),
            rewards: s.rewards.iter().map(|&r| r as f32).collect(),
            terminated: s.terminated,
            truncated: s.truncated,
            final_obs: s
                .final_obs
                .iter()
                .map(|o| o.map(|o| o.iter().map(|&x| x as f32).collect()))
                .collect(),
            episodes,
        })
    }
}
