//! The critic refitted after the generator moves (issue 26's remedy for
//! the non-stationarity an ES phase brings): rollouts with the current
//! policy under the new generator, then value-only passes of PPO's value
//! loss, before PPO resumes. The policy is left exactly as it was: the
//! actor, its log-std and the normalising statistics are not touched, and
//! the steps are not learner steps (the budget and the learning-rate
//! schedule do not see them).

use rand::seq::SliceRandom;

use super::rollout::Statistics;
use super::update::{critic_minibatch, Minibatch};
use super::{IterationStats, Ppo};
use crate::rl::learner::CriticRefit;
use crate::rl::optim::Adam;
use crate::rl::storage::RolloutBuffer;
use crate::rl::vec_env::VecEnvironment;
use crate::rl::{RlError, R};

impl Ppo {
    /// `rollouts` rollouts of `num_steps` per environment with the current
    /// (stochastic) policy, each followed by `update_epochs` value-only
    /// passes of shuffled minibatches, stepped by an Adam of the critic's
    /// own from zero moments at the current (annealed) learning rate, the
    /// gradient norm clipped as in the update. `begin` must have been
    /// called.
    pub fn refit_critic(&mut self, env: &mut dyn VecEnvironment, rollouts: usize) -> R<CriticRefit> {
        let (n, t, od, ad) = (
            self.num_envs,
            self.config.num_steps,
            self.obs_dim,
            self.action_dim,
        );
        let steps_before = self.progress.global_step;
        let span = self.critic.span();
        let mut opt = Adam::of_len(span.len(), self.opt.lr, self.config.adam_eps);
        let log_std = self.log_std().to_vec();
        let mut losses = Vec::new();
        for _ in 0..rollouts {
            let mut buffer = RolloutBuffer::new(t, n, od, ad);
            let mut ignored = IterationStats::default();
            for _ in 0..t {
                self.rollout_step(env, &log_std, &mut buffer, &mut ignored, Statistics::Frozen)?;
            }
            let last_values = self.values(&self.normalized(&self.obs));
            let rollout = buffer.finish(&last_values, self.config.gamma, self.config.gae_lambda);
            let batch = rollout.logp.len();
            let mb_size = self.config.minibatch_size.min(batch).max(1);
            let mut index: Vec<u32> = (0..batch as u32).collect();
            let mut mb = Minibatch::default();
            for _ in 0..self.config.update_epochs {
                index.shuffle(&mut self.progress.rng);
                let (mut pass, mut count) = (0.0, 0.0);
                for chunk in index.chunks(mb_size) {
                    mb.gather(&rollout, chunk, od, ad, false);
                    self.grads.fill(0.0);
                    let loss = critic_minibatch(
                        &self.critic,
                        &self.params.data[span.clone()],
                        &mb,
                        &self.config,
                        &mut self.critic_tape,
                        &mut self.grads[span.clone()],
                    );
                    let norm = opt.step(
                        &mut self.params.data[span.clone()],
                        &self.grads[span.clone()],
                        Some(self.config.max_grad_norm),
                    );
                    if !(loss.is_finite() && norm.is_finite()) {
                        return Err(RlError::Diverged {
                            learner: "PPO",
                            update: opt.step,
                            context: " (critic refit)".into(),
                            detail: format!("the value loss is {loss}, its gradient norm {norm}"),
                            likely: format!("ppo.learning_rate ({})", self.config.learning_rate),
                        });
                    }
                    pass += loss;
                    count += 1.0;
                }
                losses.push(pass / count);
            }
        }
        // Not learner steps: the budget and the schedule go on from here.
        let env_steps = self.progress.global_step - steps_before;
        self.progress.global_step = steps_before;
        let epochs = self.config.update_epochs.min(losses.len());
        Ok(CriticRefit {
            env_steps,
            first_value_loss: losses.first().copied().unwrap_or(f64::NAN),
            last_value_loss: losses.last().copied().unwrap_or(f64::NAN),
            first_rollout_value_loss: if epochs == 0 {
                f64::NAN
            } else {
                losses[..epochs].iter().sum::<f64>() / epochs as f64
            },
        })
    }
}
