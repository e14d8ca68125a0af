//! One SAC update: the twin critics' soft Bellman loss against the soft
//! targets, the actor's loss through the squashed sample, the temperature,
//! and the targets' Polyak step; backward by hand.

use super::policy::squash;
use super::Sac;
use crate::rl::mlp::{Mlp, Tape};
use crate::rl::nn::rand_distr_normal;
use crate::rl::{kernels, RlError, R};

/// Rows [a | b] from rows of `a` (width wa) and `b` (width wb).
fn concat_rows(a: &[f32], wa: usize, b: &[f32], wb: usize) -> Vec<f32> {
    let rows = a.len() / wa;
    let mut out = Vec::with_capacity(rows * (wa + wb));
    for i in 0..rows {
        out.extend_from_slice(&a[i * wa..(i + 1) * wa]);
        out.extend_from_slice(&b[i * wb..(i + 1) * wb]);
    }
    out
}

impl Sac {
    /// One gradient update from a sampled batch; returns (critic loss,
    /// actor loss).
    pub fn update(&mut self) -> R<(f64, f64)> {
        let (od, ad, b) = (self.obs_dim, self.action_dim, self.config.batch_size);
        let rows = self.buffer.sample(b, &mut self.progress.rng);
        let update = self.progress.updates + 1;
        let diverged = move |what: &str, loss: f64, key: &str| -> R<()> {
            if loss.is_finite() {
                return Ok(());
            }
            Err(RlError::Diverged {
                learner: "SAC",
                update,
                context: String::new(),
                detail: format!("the {what} loss is {loss}"),
                likely: key.to_string(),
            })
        };
        let next_noise = rand_distr_normal(&mut self.progress.rng, b * ad);
        let critic_loss = self.critic_gradient(&rows, next_noise);
        diverged(
            "critic",
            critic_loss,
            &format!("sac.learning_rate ({})", self.config.learning_rate),
        )?;
        let norm = self
            .q_opt
            .step(&mut self.q_params.data, &self.q_grads, None);
        let lr_key = format!("sac.learning_rate ({})", self.config.learning_rate);
        diverged("critic gradient norm", norm, &lr_key)?;
        diverged(
            "critic parameters' sum of squares",
            kernels::sum_squares(&self.q_params.data),
            &lr_key,
        )?;
        let obs: Vec<f32> = rows
            .chunks_exact(self.buffer.row_width())
            .flat_map(|r| r[..od].iter().copied())
            .collect();
        let noise = rand_distr_normal(&mut self.progress.rng, b * ad);
        let (actor_loss, logp) = self.actor_gradient(&obs, noise);
        let actor_key = format!(
            "sac.learning_rate ({}) or sac.alpha ({})",
            self.config.learning_rate, self.config.alpha
        );
        diverged("actor", actor_loss, &actor_key)?;
        let norm = self
            .actor_opt
            .step(&mut self.actor_params.data, &self.actor_grads, None);
        diverged("actor gradient norm", norm, &actor_key)?;
        diverged(
            "actor parameters' sum of squares",
            kernels::sum_squares(&self.actor_params.data),
            &actor_key,
        )?;
        if self.config.auto_alpha {
            // alpha loss = -mean(log_alpha (logp + target)), target = -|A|.
            let target = -(self.action_dim as f64);
            let g = -(logp.iter().map(|&l| l + target).sum::<f64>() / b as f64);
            self.alpha_opt
                .step(&mut self.alpha_params.data, &[g as f32], None);
        }
        kernels::polyak(
            &mut self.target_params.data,
            &self.q_params.data,
            self.config.tau as f32,
        );
        self.progress.updates += 1;
        Ok((critic_loss, actor_loss))
    }

    /// The critics' loss on replay rows, mean (Q_i - y)^2 summed over the
    /// twins with y = r + gamma (1 - done) (min Q'(s', a') - alpha
    /// logp(a'|s')), a' drawn with `next_noise`; its gradient goes into the
    /// critics' gradient buffer (`gradients().0`). The twins are
    /// independent networks and run side by side (rayon::join); each one's
    /// arithmetic is the same on one thread or two.
    pub fn critic_gradient(&mut self, rows: &[f32], next_noise: Vec<f64>) -> f64 {
        let (od, ad) = (self.obs_dim, self.action_dim);
        let w = self.buffer.row_width();
        let b = rows.len() / w;
        let col = |from: usize, width: usize| -> Vec<f32> {
            rows.chunks_exact(w)
                .flat_map(|r| r[from..from + width].iter().copied())
                .collect()
        };
        let (obs, act, rew, next, done) = (
            col(0, od),
            col(od, ad),
            col(od + ad, 1),
            col(od + ad + 1, od),
            col(2 * od + ad + 1, 1),
        );
        let alpha = self.alpha();
        let (q1_span, q2_span) = (self.q1.span(), self.q2.span());
        let out = self.actor.infer(&self.actor_params.data, &next, b);
        let next_pi = squash(
            &out,
            ad,
            self.config.log_std_min,
            self.config.log_std_max,
            next_noise,
        );
        let next_in = concat_rows(&next, od, &next_pi.actions, ad);
        let target = &self.target_params.data;
        let (q1t, q2t) = rayon::join(
            || self.q1.infer(&target[q1_span.clone()], &next_in, b),
            || self.q2.infer(&target[q2_span.clone()], &next_in, b),
        );
        let y: Vec<f64> = (0..b)
            .map(|i| {
                let soft = (q1t[i].min(q2t[i]) as f64) - alpha * next_pi.logp[i];
                rew[i] as f64 + self.config.gamma * (1.0 - done[i] as f64) * soft
            })
            .collect();
        let q_in = concat_rows(&obs, od, &act, ad);
        self.q_grads.fill(0.0);
        let (g1, g2) = self.q_grads.split_at_mut(q2_span.start);
        let data = &self.q_params.data;
        let (tape1, tape2) = (&mut self.tapes.q1, &mut self.tapes.q2);
        let critic_half = |net: &Mlp, params: &[f32], tape: &mut Tape, grads: &mut [f32]| {
            net.forward(params, &q_in, b, tape);
            let q = tape.output();
            let loss = (0..b).map(|i| (q[i] as f64 - y[i]).powi(2)).sum::<f64>() / b as f64;
            let d: Vec<f32> = (0..b)
                .map(|i| (2.0 * (q[i] as f64 - y[i]) / b as f64) as f32)
                .collect();
            net.backward(params, tape, &d, Some(grads), None);
            loss
        };
        let (l1, l2) = rayon::join(
            || critic_half(&self.q1, &data[q1_span.clone()], tape1, g1),
            || critic_half(&self.q2, &data[q2_span.clone()], tape2, g2),
        );
        l1 + l2
    }

    /// The actor's loss mean(alpha logp(a|s) - min Q(s, a)) on observation
    /// rows, a drawn with `noise`, through the current critics; its
    /// gradient goes into the actor's gradient buffer (`gradients().1`).
    /// Returns the loss and each row's logp.
    pub fn actor_gradient(&mut self, obs: &[f32], noise: Vec<f64>) -> (f64, Vec<f64>) {
        let (od, ad) = (self.obs_dim, self.action_dim);
        let b = obs.len() / od;
        let alpha = self.alpha();
        let (q1_span, q2_span) = (self.q1.span(), self.q2.span());
        self.actor
            .forward(&self.actor_params.data, obs, b, &mut self.tapes.actor);
        let pi = squash(
            self.tapes.actor.output(),
            ad,
            self.config.log_std_min,
            self.config.log_std_max,
            noise,
        );
        let pi_in = concat_rows(obs, od, &pi.actions, ad);
        let data = &self.q_params.data;
        let (tape1, tape2) = (&mut self.tapes.q1, &mut self.tapes.q2);
        let (q1p, q2p) = rayon::join(
            || {
                self.q1.forward(&data[q1_span.clone()], &pi_in, b, tape1);
                tape1.output().to_vec()
            },
            || {
                self.q2.forward(&data[q2_span.clone()], &pi_in, b, tape2);
                tape2.output().to_vec()
            },
        );
        // d/dq of -mean(min(q1, q2)): to the smaller one (halves on a tie).
        let share = |mine: f32, other: f32| -> f32 {
            if mine < other {
                1.0
            } else if mine > other {
                0.0
            } else {
                0.5
            }
        };
        let d1: Vec<f32> = (0..b).map(|i| -share(q1p[i], q2p[i]) / b as f32).collect();
        let d2: Vec<f32> = (0..b).map(|i| -share(q2p[i], q1p[i]) / b as f32).collect();
        let input_grad = |net: &Mlp, params: &[f32], tape: &mut Tape, d: &[f32]| {
            let mut dx = vec![0f32; b * (od + ad)];
            net.backward(params, tape, d, None, Some(&mut dx));
            dx
        };
        let (dx1, dx2) = rayon::join(
            || input_grad(&self.q1, &data[q1_span.clone()], tape1, &d1),
            || input_grad(&self.q2, &data[q2_span.clone()], tape2, &d2),
        );
        let actor_loss = (0..b)
            .map(|i| alpha * pi.logp[i] - q1p[i].min(q2p[i]) as f64)
            .sum::<f64>()
            / b as f64;
        // Back through tanh and the reparameterisation: d logp / du =
        // 2 tanh(u) (the squash correction), d logp / d log_std = -1 (the
        // Gaussian's normaliser), du / d mean = 1, du / d log_std = std eps.
        let mut d_out = vec![0f32; b * 2 * ad];
        let scale = alpha / b as f64;
        for i in 0..b {
            for j in 0..ad {
                let k = i * ad + j;
                let d_action = (dx1[i * (od + ad) + od + j] + dx2[i * (od + ad) + od + j]) as f64;
                let t = pi.u_tanh[k];
                let d_u = d_action * (1.0 - t * t) + scale * 2.0 * t;
                d_out[i * 2 * ad + j] = d_u as f32;
                if pi.inside[k] {
                    d_out[i * 2 * ad + ad + j] = (d_u * pi.noise[k] * pi.std[k] - scale) as f32;
                }
            }
        }
        self.actor_grads.fill(0.0);
        self.actor.backward(
            &self.actor_params.data,
            &mut self.tapes.actor,
            &d_out,
            Some(&mut self.actor_grads),
            None,
        );
        (actor_loss, pi.logp)
    }
}
