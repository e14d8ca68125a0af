//! Collecting PPO's data: an iteration's rollout from its own
//! environments (then the update), and outside episodes queued for the
//! next update (eeppo_reuse).

use super::{IterationStats, Ppo};
use crate::rl::nn::rand_distr_normal;
use crate::rl::storage::{ExternalEpisode, Rollout, RolloutBuffer, Step};
use crate::rl::vec_env::{check_sizes, VecEnvironment};
use crate::rl::{RlError, R};

/// Whether a rollout step's observations and returns update the running
/// statistics that normalise them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Statistics {
    Update,
    Frozen,
}

impl Ppo {
    /// Queues an episode collected with the current policy (`sample_action`)
    /// to join the next update as on-policy data: observations normalised
    /// with the current statistics (not updated), log-probabilities and
    /// values from the current networks, rewards scaled as the rollout's
    /// are, GAE over the episode.
    pub fn add_external_episode(&mut self, ep: &ExternalEpisode) -> R<()> {
        let (od, ad) = (self.obs_dim, self.action_dim);
        let steps = ep.rewards.len();
        if steps == 0 || ep.obs.len() != steps || ep.actions.len() != steps {
            return Err(RlError::Shape(format!(
                "external episode: {} observations, {} actions, {steps} rewards",
                ep.obs.len(),
                ep.actions.len()
            )));
        }
        let obs: Vec<f32> = ep.obs.iter().flat_map(|o| self.normalized(o)).collect();
        let actions: Vec<f32> = ep.actions.iter().flatten().copied().collect();
        if obs.len() != steps * od || actions.len() != steps * ad {
            return Err(RlError::Shape(
                "external episode: wrong observation or action size".into(),
            ));
        }
        let mean = self.means(&obs);
        let log_std = self.log_std();
        let logp: Vec<f32> = (0..steps)
            .map(|i| {
                (0..ad)
                    .map(|j| {
                        let std = (log_std[j] as f64).exp();
                        let z = (actions[i * ad + j] - mean[i * ad + j]) as f64 / std;
                        -0.5 * z * z - log_std[j] as f64 - 0.5 * std::f64::consts::TAU.ln()
                    })
                    .sum::<f64>() as f32
            })
            .collect();
        let values = self.values(&obs);
        let mut rewards = ep.rewards.clone();
        if self.config.normalize_rewards {
            let scale = (self.progress.return_stats.var[0] + 1e-8).sqrt();
            for r in rewards.iter_mut() {
                *r = ((*r as f64) / scale).clamp(-10.0, 10.0) as f32;
            }
        }
        let final_value = if ep.terminated {
            0.0
        } else {
            self.values(&self.normalized(&ep.final_obs))[0]
        };
        // The episode as a one-environment rollout: it ends at its last
        // step, by a termination or by the time limit (bootstrapped from
        // the final observation).
        let mut buffer = RolloutBuffer::new(steps, 1, od, ad);
        for k in 0..steps {
            let end = k + 1 == steps;
            buffer.push(Step {
                obs: &obs[k * od..(k + 1) * od],
                actions: &actions[k * ad..(k + 1) * ad],
                logp: &logp[k..k + 1],
                values: &values[k..k + 1],
                rewards: &rewards[k..k + 1],
                terminated: &[end && ep.terminated],
                truncated: &[end && !ep.terminated],
                truncation_values: &[if end { final_value } else { 0.0 }],
            });
        }
        let episode = buffer.finish(&[final_value], self.config.gamma, self.config.gae_lambda);
        self.progress
            .pending
            .get_or_insert_with(Rollout::default)
            .append(episode);
        Ok(())
    }

    /// Transitions queued for the next update.
    pub fn pending_transitions(&self) -> usize {
        self.progress.pending.as_ref().map_or(0, Rollout::len)
    }

    /// Starts (or restarts, after a checkpoint boundary) the environments.
    pub fn begin(&mut self, env: &mut dyn VecEnvironment, seed: u64) -> R<()> {
        check_sizes(env, "PPO", self.num_envs, self.obs_dim, self.action_dim)?;
        self.obs = env.reset(seed)?;
        self.progress.discounted_returns = vec![0.0; self.num_envs];
        Ok(())
    }

    /// One iteration: a rollout of `num_steps` per environment, then the
    /// update. `begin` must have been called.
    pub fn iterate(&mut self, env: &mut dyn VecEnvironment) -> R<IterationStats> {
        let (n, t, od, ad) = (
            self.num_envs,
            self.config.num_steps,
            self.obs_dim,
            self.action_dim,
        );
        let mut stats = IterationStats {
            learning_rate: self.anneal_learning_rate(),
            ..IterationStats::default()
        };
        let mut buffer = RolloutBuffer::new(t, n, od, ad);
        // The policy's std does not change within a rollout.
        let log_std = self.log_std().to_vec();
        for _ in 0..t {
            self.rollout_step(env, &log_std, &mut buffer, &mut stats, Statistics::Update)?;
        }
        let last_values = self.values(&self.normalized(&self.obs));
        let mut rollout = buffer.finish(&last_values, self.config.gamma, self.config.gae_lambda);
        // eeppo_reuse: the ES winner's episode, collected with this same
        // policy (no update since), joins the batch.
        if let Some(p) = self.progress.pending.take() {
            stats.external_transitions = p.len();
            rollout.append(p);
        }
        self.update(&rollout, &mut stats)?;
        self.progress.iteration += 1;
        stats.global_step = self.progress.global_step;
        Ok(stats)
    }

    /// Learning-rate annealing (CleanRL): linear in the iteration, from 1
    /// down to 1/iterations on the last one. The runner stops at the first
    /// iteration that reaches total_steps, so there are ceil(total / batch)
    /// iterations; counting floor() of them ran the last one at learning
    /// rate 0. Sets the optimiser's rate and returns it.
    fn anneal_learning_rate(&mut self) -> f64 {
        let batch = (self.num_envs * self.config.num_steps) as u64;
        let total_iters = self.config.total_steps.div_ceil(batch).max(1);
        let frac = 1.0 - (self.progress.iteration as f64 / total_iters as f64).min(1.0);
        self.opt.lr = if self.config.anneal_lr {
            frac * self.config.learning_rate
        } else {
            self.config.learning_rate
        };
        self.opt.lr
    }

    /// One step of every environment with the current policy (its action
    /// log-std `log_std`), pushed to `buffer`; the episodes it ends go to
    /// `stats`. `statistics`: whether the observation and return
    /// statistics learn from the step (not in a critic refit, which leaves
    /// the policy as it is).
    pub(super) fn rollout_step(
        &mut self,
        env: &mut dyn VecEnvironment,
        log_std: &[f32],
        buffer: &mut RolloutBuffer,
        stats: &mut IterationStats,
        statistics: Statistics,
    ) -> R<()> {
        let (n, ad) = (self.num_envs, self.action_dim);
        let learn = statistics == Statistics::Update;
        if self.config.normalize_obs && learn {
            self.progress.obs_stats.update(&self.obs);
        }
        let obs_norm = self.normalized(&self.obs);
        let mean = self.means(&obs_norm);
        let noise = rand_distr_normal(&mut self.progress.rng, n * ad);
        let action: Vec<f32> = (0..n * ad)
            .map(|k| mean[k] + (log_std[k % ad] as f64).exp() as f32 * noise[k] as f32)
            .collect();
        let logp: Vec<f32> = (0..n)
            .map(|i| {
                (0..ad)
                    .map(|j| {
                        let z = noise[i * ad + j];
                        -0.5 * z * z - log_std[j] as f64 - 0.5 * std::f64::consts::TAU.ln()
                    })
                    .sum::<f64>() as f32
            })
            .collect();
        let values = self.values(&obs_norm);
        let tr = env.step(&action)?;
        self.progress.global_step += n as u64;
        let rewards = self.scaled_rewards(&tr.rewards, learn);
        let mut truncation_values = vec![0f32; n];
        for (i, value) in truncation_values.iter_mut().enumerate() {
            if tr.terminated[i] || tr.truncated[i] {
                self.progress.discounted_returns[i] = 0.0;
            }
            if tr.truncated[i] && !tr.terminated[i] {
                let final_obs = tr.final_obs[i].as_ref().ok_or_else(|| {
                    RlError::Env("truncated episode without a final observation".into())
                })?;
                *value = self.values(&self.normalized(final_obs))[0];
            }
        }
        buffer.push(Step {
            obs: &obs_norm,
            actions: &action,
            logp: &logp,
            values: &values,
            rewards: &rewards,
            terminated: &tr.terminated,
            truncated: &tr.truncated,
            truncation_values: &truncation_values,
        });
        stats.episodes.extend(tr.episodes.iter().copied());
        self.obs = tr.obs;
        Ok(())
    }

    /// The rewards as the update sees them: with `normalize_rewards`,
    /// divided by the running std of the discounted return (updated here
    /// when `learn`) and clipped to +-10.
    fn scaled_rewards(&mut self, raw: &[f32], learn: bool) -> Vec<f32> {
        let mut rewards = raw.to_vec();
        if self.config.normalize_rewards {
            for (i, r) in rewards.iter_mut().enumerate() {
                self.progress.discounted_returns[i] =
                    self.progress.discounted_returns[i] * self.config.gamma + *r as f64;
            }
            let returns: Vec<f32> = self
                .progress
                .discounted_returns
                .iter()
                .map(|&x| x as f32)
                .collect();
            if learn {
                self.progress.return_stats.update(&returns);
            }
            let scale = (self.progress.return_stats.var[0] + 1e-8).sqrt();
            for r in rewards.iter_mut() {
                *r = ((*r as f64) / scale).clamp(-10.0, 10.0) as f32;
            }
        }
        rewards
    }
}
