//! Collecting SAC's data: one step of every environment into the replay
//! buffer, then the updates it pays for (`updates_per_step`).

use rand::Rng;
use serde::Serialize;

use super::Sac;
use crate::rl::vec_env::{check_sizes, VecEnvironment};
use crate::rl::R;

/// Losses of the last update.
#[derive(Debug, Clone, Default, Serialize)]
pub struct SacStats {
    pub global_step: u64,
    pub critic_loss: f64,
    pub actor_loss: f64,
    pub alpha: f64,
    pub episodes: Vec<(f64, usize)>,
}

impl Sac {
    /// Starts (or restarts, after a checkpoint boundary) the environments.
    pub fn begin(&mut self, env: &mut dyn VecEnvironment, seed: u64) -> R<()> {
        check_sizes(env, "SAC", self.num_envs, self.obs_dim, self.action_dim)?;
        self.obs = env.reset(seed)?;
        Ok(())
    }

    /// One environment step of every environment (random actions during
    /// warm-up), then `updates_per_step` updates per environment step.
    pub fn step(&mut self, env: &mut dyn VecEnvironment) -> R<SacStats> {
        let (n, ad) = (self.num_envs, self.action_dim);
        let actions: Vec<f32> = if self.progress.global_step < self.config.learning_starts {
            (0..n * ad)
                .map(|_| self.progress.rng.gen_range(-1.0f32..1.0))
                .collect()
        } else {
            let obs = self.obs.clone();
            self.sample_actions(&obs).actions
        };
        let tr = env.step(&actions)?;
        let od = self.obs_dim;
        for i in 0..n {
            // Bootstrap through a truncation: the stored next state is the
            // episode's final observation and the transition is not terminal.
            let next = tr.final_obs[i]
                .as_deref()
                .unwrap_or(&tr.obs[i * od..(i + 1) * od]);
            self.buffer.push(
                &self.obs[i * od..(i + 1) * od],
                &actions[i * ad..(i + 1) * ad],
                tr.rewards[i],
                next,
                tr.terminated[i],
            );
        }
        self.progress.global_step += n as u64;
        self.obs = tr.obs;
        let mut stats = SacStats {
            episodes: tr.episodes,
            ..Default::default()
        };
        if self.progress.global_step >= self.config.learning_starts
            && self.buffer.len() >= self.config.batch_size
        {
            self.progress.update_debt += self.config.updates_per_step * n as f64;
            while self.progress.update_debt >= 1.0 {
                let (c, a) = self.update()?;
                stats.critic_loss = c;
                stats.actor_loss = a;
                self.progress.update_debt -= 1.0;
            }
        }
        stats.global_step = self.progress.global_step;
        stats.alpha = self.alpha();
        Ok(stats)
    }
}
