//! The PPO update: `update_epochs` passes of shuffled minibatches of the
//! clipped surrogate (eq. 17), the clipped value loss and the entropy
//! bonus, backward by hand through the actor and the critic side by side.

use rand::seq::SliceRandom;

use super::{IterationStats, Ppo, PpoConfig};
use crate::rl::kernels;
use crate::rl::mlp::{Mlp, Tape};
use crate::rl::storage::Rollout;
use crate::rl::{RlError, R};

/// The per-sample clipped surrogate (eq. 17) and its derivative in the
/// ratio: max(-A r, -A clip(r, 1 - c, 1 + c)). Where the two branches tie
/// (inside the clip) the derivative is -A, beyond it the clipped branch
/// wins and passes none.
pub fn surrogate_and_grad(ratio: f64, adv: f64, clip: f64) -> (f64, f64) {
    let unclipped = -adv * ratio;
    let clipped = -adv * ratio.clamp(1.0 - clip, 1.0 + clip);
    let inside = (1.0 - clip..=1.0 + clip).contains(&ratio);
    let grad = if inside || unclipped > clipped {
        -adv
    } else {
        0.0
    };
    (unclipped.max(clipped), grad)
}

/// The losses of one minibatch (for the statistics and the divergence check).
struct MinibatchLosses {
    policy: f64,
    value: f64,
    entropy: f64,
    log_ratio: Vec<f64>,
}

/// One minibatch, gathered from the rollout.
#[derive(Default)]
pub(super) struct Minibatch {
    rows: usize,
    obs: Vec<f32>,
    actions: Vec<f32>,
    logp: Vec<f32>,
    advantages: Vec<f32>,
    returns: Vec<f32>,
    values: Vec<f32>,
}

impl Minibatch {
    pub(super) fn gather(&mut self, r: &Rollout, index: &[u32], od: usize, ad: usize, norm_adv: bool) {
        self.rows = index.len();
        for v in [
            &mut self.obs,
            &mut self.actions,
            &mut self.logp,
            &mut self.advantages,
            &mut self.returns,
            &mut self.values,
        ] {
            v.clear();
        }
        for &i in index {
            let i = i as usize;
            self.obs.extend_from_slice(&r.obs[i * od..(i + 1) * od]);
            self.actions
                .extend_from_slice(&r.actions[i * ad..(i + 1) * ad]);
            self.logp.push(r.logp[i]);
            self.advantages.push(r.advantages[i]);
            self.returns.push(r.returns[i]);
            self.values.push(r.values[i]);
        }
        // Advantage normalisation per minibatch (CleanRL; the sample std).
        if norm_adv && self.rows > 1 {
            let n = self.rows as f64;
            let mean = self.advantages.iter().map(|&x| x as f64).sum::<f64>() / n;
            let var = self
                .advantages
                .iter()
                .map(|&x| (x as f64 - mean).powi(2))
                .sum::<f64>()
                / (n - 1.0);
            let std = var.sqrt() + 1e-8;
            for x in self.advantages.iter_mut() {
                *x = ((*x as f64 - mean) / std) as f32;
            }
        }
    }
}

/// The actor's half of a minibatch: the clipped surrogate through the
/// Gaussian log-density into the mean (backward through the actor, into
/// `grads`) and into the log-std (returned, one value per dimension).
/// Returns (policy loss, log ratios, d loss / d log_std).
fn actor_minibatch(
    actor: &Mlp,
    params: &[f32],
    log_std: &[f32],
    mb: &Minibatch,
    clip: f64,
    tape: &mut Tape,
    grads: &mut [f32],
) -> (f64, Vec<f64>, Vec<f64>) {
    let (m, ad) = (mb.rows, log_std.len());
    actor.forward(params, &mb.obs, m, tape);
    let mean = tape.output();
    let std: Vec<f64> = log_std.iter().map(|&l| (l as f64).exp()).collect();
    let half_log_tau = 0.5 * std::f64::consts::TAU.ln();
    let mut d_mean = vec![0f32; m * ad];
    let mut d_log_std = vec![0f64; ad];
    let mut log_ratio = Vec::with_capacity(m);
    let mut policy = 0.0;
    for i in 0..m {
        let row = i * ad..(i + 1) * ad;
        let z: Vec<f64> = row
            .clone()
            .map(|k| (mb.actions[k] - mean[k]) as f64 / std[k - i * ad])
            .collect();
        let logp: f64 = (0..ad)
            .map(|j| -0.5 * z[j] * z[j] - log_std[j] as f64 - half_log_tau)
            .sum();
        let lr = logp - mb.logp[i] as f64;
        let ratio = lr.exp();
        let (loss, d_ratio) = surrogate_and_grad(ratio, mb.advantages[i] as f64, clip);
        policy += loss / m as f64;
        log_ratio.push(lr);
        // d logp / d mean_j = z_j / std_j; d logp / d log_std_j = z_j^2 - 1.
        let d_logp = d_ratio * ratio / m as f64;
        for j in 0..ad {
            d_mean[i * ad + j] = (d_logp * z[j] / std[j]) as f32;
            d_log_std[j] += d_logp * (z[j] * z[j] - 1.0);
        }
    }
    actor.backward(params, tape, &d_mean, Some(grads), None);
    (policy, log_ratio, d_log_std)
}

/// The critic's half: the (clipped) value loss, 0.5 mean(max(unclipped,
/// clipped)), backward through the critic scaled by `vf_coef`. Returns the
/// value loss.
pub(super) fn critic_minibatch(
    critic: &Mlp,
    params: &[f32],
    mb: &Minibatch,
    config: &PpoConfig,
    tape: &mut Tape,
    grads: &mut [f32],
) -> f64 {
    let m = mb.rows;
    critic.forward(params, &mb.obs, m, tape);
    let v = tape.output();
    let c = config.clip_coef;
    let mut loss = 0.0;
    let mut d_v = vec![0f32; m];
    for i in 0..m {
        let (vi, ret, old) = (v[i] as f64, mb.returns[i] as f64, mb.values[i] as f64);
        let unclipped = (vi - ret).powi(2);
        // d/dv of each branch; the clipped one passes no gradient outside.
        let d_unclipped = 2.0 * (vi - ret);
        let (per_sample, d) = if config.clip_vloss {
            let delta = vi - old;
            let v_clipped = old + delta.clamp(-c, c);
            let clipped = (v_clipped - ret).powi(2);
            let d_clipped = if (-c..=c).contains(&delta) {
                2.0 * (v_clipped - ret)
            } else {
                0.0
            };
            if unclipped > clipped {
                (unclipped, d_unclipped)
            } else if clipped > unclipped {
                (clipped, d_clipped)
            } else {
                (unclipped, 0.5 * (d_unclipped + d_clipped))
            }
        } else {
            (unclipped, d_unclipped)
        };
        loss += 0.5 * per_sample / m as f64;
        d_v[i] = (config.vf_coef * 0.5 * d / m as f64) as f32;
    }
    critic.backward(params, tape, &d_v, Some(grads), None);
    loss
}

impl Ppo {
    /// The PPO update on a collected rollout: `update_epochs` passes of
    /// shuffled minibatches. Fills the loss fields of `stats`. The actor's
    /// and the critic's halves of each minibatch are independent networks
    /// and run side by side (rayon::join); each half's arithmetic is the
    /// same on one thread or two.
    pub fn update(&mut self, rollout: &Rollout, stats: &mut IterationStats) -> R<()> {
        let (od, ad) = (self.obs_dim, self.action_dim);
        let batch = rollout.logp.len();
        let mb_size = self.config.minibatch_size.min(batch).max(1);
        let mut index: Vec<u32> = (0..batch as u32).collect();
        let (mut pl, mut vl, mut ent, mut kl, mut cf, mut count) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        let c = self.config.clip_coef;
        let mut mb = Minibatch::default();
        for _ in 0..self.config.update_epochs {
            index.shuffle(&mut self.progress.rng);
            for chunk in index.chunks(mb_size) {
                mb.gather(rollout, chunk, od, ad, self.config.norm_adv);
                let losses = self.minibatch(&mb);
                let loss = losses.policy - self.config.ent_coef * losses.entropy
                    + self.config.vf_coef * losses.value;
                // A diverged learner stops here, before the step spreads the
                // NaN into the weights (the last checkpoint stays good).
                if !loss.is_finite() {
                    return Err(RlError::Diverged {
                        learner: "PPO",
                        update: self.opt.step + 1,
                        context: format!(" (iteration {})", self.progress.iteration),
                        detail: format!(
                            "the loss is {loss} (policy {}, value {})",
                            losses.policy, losses.value
                        ),
                        likely: format!("ppo.learning_rate ({})", self.config.learning_rate),
                    });
                }
                let norm = self.opt.step(
                    &mut self.params.data,
                    &self.grads,
                    Some(self.config.max_grad_norm),
                );
                let squares = kernels::sum_squares(&self.params.data);
                if !(norm.is_finite() && squares.is_finite()) {
                    return Err(RlError::Diverged {
                        learner: "PPO",
                        // A non-finite norm skipped the step (the counter too).
                        update: self.opt.step + u64::from(!norm.is_finite()),
                        context: format!(" (iteration {})", self.progress.iteration),
                        detail: if norm.is_finite() {
                            "a parameter became non-finite".into()
                        } else {
                            format!("the gradient norm is {norm}")
                        },
                        likely: format!("ppo.learning_rate ({})", self.config.learning_rate),
                    });
                }
                // Diagnostics (CleanRL's approx_kl and clip fraction).
                let m = losses.log_ratio.len() as f64;
                kl += losses
                    .log_ratio
                    .iter()
                    .map(|&lr| (lr.exp() - 1.0) - lr)
                    .sum::<f64>()
                    / m;
                cf += losses
                    .log_ratio
                    .iter()
                    .filter(|&&lr| (lr.exp() - 1.0).abs() > c)
                    .count() as f64
                    / m;
                pl += losses.policy;
                vl += losses.value;
                ent += losses.entropy;
                count += 1.0;
            }
        }
        stats.policy_loss = pl / count;
        stats.value_loss = vl / count;
        stats.entropy = ent / count;
        stats.approx_kl = kl / count;
        stats.clip_fraction = cf / count;
        Ok(())
    }

    /// The loss and its gradient (laid out as `params()`) on the rows
    /// `index` of `rollout`, without a step (for the gradient checks).
    pub fn loss_gradient(&mut self, rollout: &Rollout, index: &[u32]) -> (f64, Vec<f32>) {
        let mut mb = Minibatch::default();
        mb.gather(
            rollout,
            index,
            self.obs_dim,
            self.action_dim,
            self.config.norm_adv,
        );
        let l = self.minibatch(&mb);
        let loss = l.policy - self.config.ent_coef * l.entropy + self.config.vf_coef * l.value;
        (loss, self.grads.clone())
    }

    /// The loss gradient of one minibatch into `self.grads`.
    fn minibatch(&mut self, mb: &Minibatch) -> MinibatchLosses {
        self.grads.fill(0.0);
        let (actor_span, critic_span) = (self.actor.span(), self.critic.span());
        let data = &self.params.data;
        let log_std = &data[self.log_std.clone()];
        // Spans in creation order: actor, critic, log-std.
        let (g_actor, rest) = self.grads.split_at_mut(critic_span.start);
        let (g_critic, g_log_std) = rest.split_at_mut(critic_span.len());
        let (actor, critic, config) = (&self.actor, &self.critic, &self.config);
        let (actor_tape, critic_tape) = (&mut self.actor_tape, &mut self.critic_tape);
        let ((policy, log_ratio, d_log_std), value) = rayon::join(
            || {
                actor_minibatch(
                    actor,
                    &data[actor_span],
                    log_std,
                    mb,
                    config.clip_coef,
                    actor_tape,
                    g_actor,
                )
            },
            || {
                critic_minibatch(
                    critic,
                    &data[critic_span.clone()],
                    mb,
                    config,
                    critic_tape,
                    g_critic,
                )
            },
        );
        // Entropy of the diagonal Gaussian: sum(log_std + 0.5 ln(2 pi e));
        // the loss carries -ent_coef times it.
        for (g, d) in g_log_std.iter_mut().zip(&d_log_std) {
            *g = (d - config.ent_coef) as f32;
        }
        let entropy = log_std.iter().map(|&l| l as f64).sum::<f64>()
            + 0.5 * (1.0 + std::f64::consts::TAU.ln()) * self.action_dim as f64;
        MinibatchLosses {
            policy,
            value,
            entropy,
            log_ratio,
        }
    }
}
