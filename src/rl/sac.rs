//! Soft actor-critic (Haarnoja et al. 2018), as ETG-RL's baseline: a
//! tanh-squashed Gaussian actor, twin Q networks with soft-updated targets,
//! a fixed or automatically tuned temperature, a bounded replay buffer of f32
//! rows, random warm-up steps, and a configurable update-to-data ratio.

use std::path::Path;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::checkpoint;
use super::kernels;
use super::mlp::{Mlp, ParamSet, Tape};
use super::nn::{rand_distr_normal, Activation};
use super::optim::Adam;
use super::storage::ReplayBuffer;
use super::tensors::Tensors;
use super::vec_env::{check_sizes, VecEnvironment};

use super::learner::{
    mlp_params, read_section, section_as, Hyperparameters, Learner, Registration,
};
use super::{RlError, R};
use crate::check::{at_least, hidden, within};

/// Every SAC hyperparameter. Defaults: ETG-RL's SAC (PaddleRobotics
/// QuadrupedalRobots/ETGRL/train.py and alg/sac.py).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SacConfig {
    /// Actor and critics, ETG-RL: 256, 256.
    pub hidden: Vec<usize>,
    /// ETG-RL: ReLU.
    pub activation: Activation,
    /// Actor and critic learning rate, ETG-RL: 3e-4.
    pub learning_rate: f64,
    /// ETG-RL: 0.99.
    pub gamma: f64,
    /// Target smoothing, ETG-RL: 0.005.
    pub tau: f64,
    /// Temperature, ETG-RL: 0.2 fixed.
    pub alpha: f64,
    /// Tune alpha toward entropy -action_dim (Haarnoja et al. 2018b).
    pub auto_alpha: bool,
    /// ETG-RL: 256.
    pub batch_size: usize,
    /// Transitions kept, ETG-RL: 1e6.
    pub buffer_size: usize,
    /// Uniform random actions before learning, ETG-RL: 1e4.
    pub learning_starts: u64,
    /// Gradient updates per environment step (per transition), ETG-RL: 1.
    pub updates_per_step: f64,
    /// log-std clip of the actor, ETG-RL: [-20, 2].
    pub log_std_min: f64,
    pub log_std_max: f64,
    /// Retired: SAC's budget is its experiment's (`total_steps` or
    /// `budgets`) and SAC never read this. Files written before it was
    /// retired carry it; it is read from them and ignored, never written.
    #[serde(rename = "total_steps", skip_serializing)]
    pub retired_total_steps: Option<u64>,
}

impl Default for SacConfig {
    fn default() -> Self {
        Self {
            hidden: vec![256, 256],
            activation: Activation::Relu,
            learning_rate: 3e-4,
            gamma: 0.99,
            tau: 0.005,
            alpha: 0.2,
            auto_alpha: false,
            batch_size: 256,
            buffer_size: 1_000_000,
            learning_starts: 10_000,
            updates_per_step: 1.0,
            log_std_min: -20.0,
            log_std_max: 2.0,
            retired_total_steps: None,
        }
    }
}

/// At most this many gradient updates per environment step.
pub const MAX_UPDATES_PER_STEP: f64 = 64.0;

impl Hyperparameters for SacConfig {
    fn check(&self) -> Result<(), String> {
        hidden("sac.hidden", &self.hidden)?;
        within(
            "sac.learning_rate",
            self.learning_rate,
            f64::MIN_POSITIVE,
            1.0,
        )?;
        within("sac.gamma", self.gamma, 0.0, 1.0)?;
        within("sac.tau", self.tau, f64::MIN_POSITIVE, 1.0)?;
        within("sac.alpha", self.alpha, 0.0, 1e3)?;
        at_least("sac.batch_size", self.batch_size, 1)?;
        at_least("sac.buffer_size", self.buffer_size, self.batch_size.max(1))?;
        within(
            "sac.updates_per_step",
            self.updates_per_step,
            0.0,
            MAX_UPDATES_PER_STEP,
        )?;
        within("sac.log_std_min", self.log_std_min, -100.0, 100.0)?;
        within("sac.log_std_max", self.log_std_max, self.log_std_min, 100.0)
    }
}

impl Learner for Sac {
    fn kind(&self) -> &'static str {
        "sac"
    }
    fn steps(&self) -> u64 {
        self.global_step
    }
    fn begin(&mut self, env: &mut dyn VecEnvironment, seed: u64) -> R<()> {
        Sac::begin(self, env, seed)
    }
    fn advance(&mut self, env: &mut dyn VecEnvironment) -> R<super::learner::Metrics> {
        if self.policy_only {
            return Err(self.unsupported("training a compact final policy"));
        }
        let stats = self.step(env)?;
        if stats.global_step < self.config.learning_starts {
            return Ok(Vec::new());
        }
        Ok(vec![
            ("sac/critic_loss", stats.critic_loss),
            ("sac/actor_loss", stats.actor_loss),
            ("sac/alpha", stats.alpha),
        ])
    }
    fn act(&self, obs: &[f32]) -> R<Vec<f32>> {
        self.act_deterministic(obs)
    }
    fn save(&self, dir: &Path, extra: serde_json::Value) -> R<()> {
        Sac::save(self, dir, extra)
    }
    fn save_policy(&self, dir: &Path, extra: serde_json::Value) -> R<()> {
        Sac::save_policy(self, dir, extra)
    }
}

/// SAC in the learner registry (`learner::LEARNERS`).
pub const REGISTRATION: Registration = Registration {
    kind: "sac",
    on_policy: false,
    read: |section| read_section::<SacConfig>("sac", section),
    build: |section, shape| {
        let config: SacConfig = section_as("sac", section)?;
        let sac = Sac::new(
            config,
            shape.obs_dim,
            shape.action_dim,
            shape.num_envs,
            shape.seed,
        )?;
        Ok(Box::new(sac))
    },
    memory_bytes: |section, shape| {
        let Ok(c) = section_as::<SacConfig>("sac", section) else {
            return 0;
        };
        let (od, ad) = (shape.obs_dim, shape.action_dim);
        // A full replay buffer (saved and loaded in place,
        // docs/bench/memory.md), and the actor and four critics' weights,
        // gradients and two Adam moments, f32.
        let row = (2 * od + ad + 2) as u64;
        let buffer = 4 * row * c.buffer_size as u64;
        let actor = mlp_params(&c.hidden, od, 2 * ad);
        let critics = 2 * mlp_params(&c.hidden, od + ad, 1);
        buffer + 16 * (actor + 2 * critics)
    },
    memory_key: "sac.buffer_size",
    // The slowest of docs/results/sweep's 6 SAC-family jobs (compute.md):
    // 400 000 learner steps in 125.9 min on one core.
    steps_per_second: 53.0,
    load: |dir, n| Sac::load(dir, n).map(|(l, e)| (Box::new(l) as Box<dyn Learner>, e)),
};

/// The name of the replay buffer's raw file in a checkpoint (`replay.f32`).
const REPLAY: &str = "replay";

#[derive(Debug, Clone, Serialize, Deserialize)]
struct SacState {
    config: SacConfig,
    obs_dim: usize,
    action_dim: usize,
    num_envs: usize,
    global_step: u64,
    updates: u64,
    update_debt: f64,
    rng: ChaCha8Rng,
    adam_steps: [u64; 3],
    buffer_len: usize,
    buffer_next: usize,
}

/// Losses of the last update.
#[derive(Debug, Clone, Default, Serialize)]
pub struct SacStats {
    pub global_step: u64,
    pub critic_loss: f64,
    pub actor_loss: f64,
    pub alpha: f64,
    pub episodes: Vec<(f64, usize)>,
}

/// 2 (ln 2 - u - softplus(-2u)) = log(1 - tanh(u)^2), stable for large |u|.
fn log_one_minus_tanh_sq_f64(u: f64) -> f64 {
    let x = -2.0 * u;
    let softplus = x.max(0.0) + (-x.abs()).exp().ln_1p();
    2.0 * (2f64.ln() - u - softplus)
}

/// A squashed Gaussian sample for each row of the actor's output
/// (mean | log-std, log-std clamped): the pre-squash u, the action tanh(u),
/// log pi(a|s) with the tanh correction, and what the backward pass needs.
struct Squashed {
    actions: Vec<f32>,
    logp: Vec<f64>,
    u_tanh: Vec<f64>,
    noise: Vec<f64>,
    std: Vec<f64>,
    /// The log-std was inside its clamp (a gradient passes).
    inside: Vec<bool>,
}

fn squash(out: &[f32], ad: usize, min: f64, max: f64, noise: Vec<f64>) -> Squashed {
    let rows = out.len() / (2 * ad);
    let half_log_tau = 0.5 * std::f64::consts::TAU.ln();
    let mut s = Squashed {
        actions: Vec::with_capacity(rows * ad),
        logp: Vec::with_capacity(rows),
        u_tanh: Vec::with_capacity(rows * ad),
        std: Vec::with_capacity(rows * ad),
        inside: Vec::with_capacity(rows * ad),
        noise,
    };
    for i in 0..rows {
        let mut logp = 0.0;
        for j in 0..ad {
            let mean = out[i * 2 * ad + j] as f64;
            let raw = out[i * 2 * ad + ad + j] as f64;
            let log_std = raw.clamp(min, max);
            let std = log_std.exp();
            let eps = s.noise[i * ad + j];
            let u = mean + std * eps;
            logp += -0.5 * eps * eps - log_std - half_log_tau - log_one_minus_tanh_sq_f64(u);
            let t = u.tanh();
            s.actions.push(t as f32);
            s.u_tanh.push(t);
            s.std.push(std);
            s.inside.push((min..=max).contains(&raw));
        }
        s.logp.push(logp);
    }
    s
}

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

/// Reusable forward tapes of the actor's and the online critics' passes.
#[derive(Default)]
struct Tapes {
    actor: Tape,
    q1: Tape,
    q2: Tape,
}

pub struct Sac {
    pub config: SacConfig,
    pub obs_dim: usize,
    pub action_dim: usize,
    pub num_envs: usize,
    actor_params: ParamSet,
    /// q1 then q2; the targets have the same layout, so `q1` and `q2`
    /// describe both.
    q_params: ParamSet,
    target_params: ParamSet,
    alpha_params: ParamSet,
    actor: Mlp,
    q1: Mlp,
    q2: Mlp,
    actor_opt: Adam,
    q_opt: Adam,
    alpha_opt: Adam,
    actor_grads: Vec<f32>,
    q_grads: Vec<f32>,
    tapes: Tapes,
    pub buffer: ReplayBuffer,
    rng: ChaCha8Rng,
    pub global_step: u64,
    pub updates: u64,
    update_debt: f64,
    obs: Vec<f32>,
    /// Loaded from a compact final policy (`save_policy`): it acts, and
    /// refuses to train (no critics, no optimiser moments, no buffer).
    pub policy_only: bool,
}

impl Sac {
    pub fn new(
        config: SacConfig,
        obs_dim: usize,
        action_dim: usize,
        num_envs: usize,
        seed: u64,
    ) -> R<Self> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let sizes = |i: usize, o: usize| [vec![i], config.hidden.clone(), vec![o]].concat();
        let (mut ap, mut qp, mut tp, mut alp) = (
            ParamSet::default(),
            ParamSet::default(),
            ParamSet::default(),
            ParamSet::default(),
        );
        let act = config.activation;
        let actor = Mlp::new(
            &mut ap,
            "actor",
            &sizes(obs_dim, 2 * action_dim),
            act,
            0.01,
            &mut rng,
        );
        let q_sizes = sizes(obs_dim + action_dim, 1);
        let mut q_net =
            |p: &mut ParamSet, name: &str| Mlp::new(p, name, &q_sizes, act, 1.0, &mut rng);
        let (q1, q2) = (q_net(&mut qp, "q1"), q_net(&mut qp, "q2"));
        // Targets start as copies of the online critics (drawn and then
        // overwritten, as the reference implementation does: the stream of
        // draws stays the same).
        let _ = (q_net(&mut tp, "q1"), q_net(&mut tp, "q2"));
        tp.data.copy_from_slice(&qp.data);
        alp.add("log_alpha", &[1], vec![config.alpha.ln() as f32]);
        let lr = config.learning_rate;
        Ok(Self {
            actor_opt: Adam::new(&ap, lr, 1e-8),
            q_opt: Adam::new(&qp, lr, 1e-8),
            alpha_opt: Adam::new(&alp, lr, 1e-8),
            actor_grads: vec![0.0; ap.len()],
            q_grads: vec![0.0; qp.len()],
            tapes: Tapes::default(),
            buffer: ReplayBuffer::new(obs_dim, action_dim, config.buffer_size),
            config,
            obs_dim,
            action_dim,
            num_envs,
            actor_params: ap,
            q_params: qp,
            target_params: tp,
            alpha_params: alp,
            actor,
            q1,
            q2,
            rng,
            global_step: 0,
            updates: 0,
            update_debt: 0.0,
            policy_only: false,
            obs: Vec::new(),
        })
    }

    /// The temperature.
    pub fn alpha(&self) -> f64 {
        (self.alpha_params.data[0] as f64).exp()
    }

    /// Samples squashed actions for rows of `obs` (SAC's own stream).
    fn sample_actions(&mut self, obs: &[f32]) -> Squashed {
        let rows = obs.len() / self.obs_dim;
        let out = self.actor.infer(&self.actor_params.data, obs, rows);
        let noise = rand_distr_normal(&mut self.rng, rows * self.action_dim);
        squash(
            &out,
            self.action_dim,
            self.config.log_std_min,
            self.config.log_std_max,
            noise,
        )
    }

    /// The deterministic action tanh(mean) for observations, one row each.
    pub fn act_deterministic(&self, obs: &[f32]) -> R<Vec<f32>> {
        if !obs.len().is_multiple_of(self.obs_dim) {
            return Err(RlError::Shape(format!(
                "SAC: {} observation values are not rows of {}",
                obs.len(),
                self.obs_dim
            )));
        }
        let rows = obs.len() / self.obs_dim;
        let out = self.actor.infer(&self.actor_params.data, obs, rows);
        let ad = self.action_dim;
        Ok((0..rows * ad)
            .map(|k| kernels::tanh_f32(out[(k / ad) * 2 * ad + k % ad]))
            .collect())
    }

    /// Starts (or restarts, after a checkpoint boundary) the environments.
    pub fn begin(&mut self, env: &mut dyn VecEnvironment, seed: u64) -> R<()> {
        check_sizes(env, "SAC", self.num_envs, self.obs_dim, self.action_dim)?;
        self.obs = env.reset(seed)?;
        Ok(())
    }

    /// One gradient update from a sampled batch; returns (critic loss,
    /// actor loss).
    pub fn update(&mut self) -> R<(f64, f64)> {
        let (od, ad, b) = (self.obs_dim, self.action_dim, self.config.batch_size);
        let rows = self.buffer.sample(b, &mut self.rng);
        let update = self.updates + 1;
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
        let next_noise = rand_distr_normal(&mut self.rng, b * ad);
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
        let noise = rand_distr_normal(&mut self.rng, b * ad);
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
        self.updates += 1;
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

    /// The last gradients: (critics q1 then q2, actor), laid out as
    /// `params()`.
    pub fn gradients(&self) -> (&[f32], &[f32]) {
        (&self.q_grads, &self.actor_grads)
    }

    /// The parameter sets: (actor, critics q1 then q2, targets).
    pub fn params(&self) -> (&ParamSet, &ParamSet, &ParamSet) {
        (&self.actor_params, &self.q_params, &self.target_params)
    }

    /// One environment step of every environment (random actions during
    /// warm-up), then `updates_per_step` updates per environment step.
    pub fn step(&mut self, env: &mut dyn VecEnvironment) -> R<SacStats> {
        let (n, ad) = (self.num_envs, self.action_dim);
        let actions: Vec<f32> = if self.global_step < self.config.learning_starts {
            (0..n * ad)
                .map(|_| self.rng.gen_range(-1.0f32..1.0))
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
        self.global_step += n as u64;
        self.obs = tr.obs;
        let mut stats = SacStats {
            episodes: tr.episodes,
            ..Default::default()
        };
        if self.global_step >= self.config.learning_starts
            && self.buffer.len() >= self.config.batch_size
        {
            self.update_debt += self.config.updates_per_step * n as f64;
            while self.update_debt >= 1.0 {
                let (c, a) = self.update()?;
                stats.critic_loss = c;
                stats.actor_loss = a;
                self.update_debt -= 1.0;
            }
        }
        stats.global_step = self.global_step;
        stats.alpha = self.alpha();
        Ok(stats)
    }

    fn state(&self) -> SacState {
        SacState {
            config: self.config.clone(),
            obs_dim: self.obs_dim,
            action_dim: self.action_dim,
            num_envs: self.num_envs,
            global_step: self.global_step,
            updates: self.updates,
            update_debt: self.update_debt,
            rng: self.rng.clone(),
            adam_steps: [self.actor_opt.step, self.q_opt.step, self.alpha_opt.step],
            buffer_len: self.buffer.len,
            buffer_next: self.buffer.next,
        }
    }

    pub fn save(&self, dir: &Path, extra: serde_json::Value) -> R<()> {
        let mut tensors = Tensors::new();
        for (prefix, p) in [
            ("actor/", &self.actor_params),
            ("q/", &self.q_params),
            ("alpha/", &self.alpha_params),
        ] {
            tensors.extend(p.tensors(&p.data, prefix, ""));
        }
        // The targets share the critics' layout.
        tensors.extend(
            self.q_params
                .tensors(&self.target_params.data, "target/", ""),
        );
        tensors.extend(
            self.actor_opt
                .state_tensors(&self.actor_params, "adam_actor"),
        );
        tensors.extend(self.q_opt.state_tensors(&self.q_params, "adam_q"));
        tensors.extend(
            self.alpha_opt
                .state_tensors(&self.alpha_params, "adam_alpha"),
        );
        let mut json =
            serde_json::to_value(self.state()).map_err(|err| RlError::checkpoint(dir, err))?;
        json["extra"] = extra;
        json[checkpoint::LEARNER_KEY] = "sac".into();
        // The replay buffer is streamed from its own memory: no copy.
        let replay = [checkpoint::RawArray {
            name: REPLAY,
            data: &self.buffer.data,
        }];
        let raw: &[checkpoint::RawArray] = if self.buffer.len > 0 { &replay } else { &[] };
        checkpoint::save_with(dir, &tensors, &json, raw)
    }

    /// Saves what acting needs: the actor's weights (a 0.4 M-step SAC's
    /// checkpoint is mostly its replay buffer, ~170 MB; this is ~0.3 MB).
    pub fn save_policy(&self, dir: &Path, extra: serde_json::Value) -> R<()> {
        let tensors = self
            .actor_params
            .tensors(&self.actor_params.data, "actor/", "");
        let mut json =
            serde_json::to_value(self.state()).map_err(|err| RlError::checkpoint(dir, err))?;
        json["buffer_len"] = 0.into();
        json["buffer_next"] = 0.into();
        json["extra"] = extra;
        json[checkpoint::LEARNER_KEY] = "sac".into();
        json[checkpoint::POLICY_ONLY_KEY] = true.into();
        checkpoint::save(dir, &tensors, &json)
    }

    pub fn load(dir: &Path, num_envs: usize) -> R<(Self, serde_json::Value)> {
        let (tensors, json) = checkpoint::load(dir)?;
        let s: SacState = checkpoint::parse_state(dir, &json)?;
        checkpoint::check_num_envs(dir, s.num_envs, num_envs)?;
        let mut sac = Sac::new(s.config.clone(), s.obs_dim, s.action_dim, num_envs, 0)?;
        sac.policy_only = checkpoint::is_policy_only(&json);
        if sac.policy_only {
            let mut data = std::mem::take(&mut sac.actor_params.data);
            sac.actor_params
                .restore(&mut data, &tensors, "actor/", "", dir)?;
            sac.actor_params.data = data;
            sac.global_step = s.global_step;
            sac.updates = s.updates;
            let extra = json.get("extra").cloned();
            return Ok((sac, extra.unwrap_or(serde_json::Value::Null)));
        }
        for (prefix, which) in [("actor/", 0), ("q/", 1), ("target/", 2), ("alpha/", 3)] {
            let set = match which {
                0 => &mut sac.actor_params,
                1 => &mut sac.q_params,
                2 => &mut sac.target_params,
                _ => &mut sac.alpha_params,
            };
            let mut data = std::mem::take(&mut set.data);
            set.restore(&mut data, &tensors, prefix, "", dir)?;
            set.data = data;
        }
        sac.actor_opt.load_state(
            &sac.actor_params,
            "adam_actor",
            &tensors,
            s.adam_steps[0],
            dir,
        )?;
        sac.q_opt
            .load_state(&sac.q_params, "adam_q", &tensors, s.adam_steps[1], dir)?;
        sac.alpha_opt.load_state(
            &sac.alpha_params,
            "adam_alpha",
            &tensors,
            s.adam_steps[2],
            dir,
        )?;
        if s.buffer_len > 0 {
            sac.buffer.data = match checkpoint::load_raw(dir, REPLAY)? {
                Some(rows) => rows,
                // Checkpoints before 2026-12-16 kept it as a tensor.
                None => tensors
                    .get("replay")
                    .ok_or_else(|| RlError::checkpoint(dir, "missing the replay buffer"))?
                    .data
                    .clone(),
            };
            let w = sac.buffer.row_width();
            if sac.buffer.data.len() % w != 0 || sac.buffer.data.len() / w < s.buffer_len {
                return Err(RlError::checkpoint(
                    dir,
                    format!(
                        "replay buffer of {} values is not {} rows of {w}",
                        sac.buffer.data.len(),
                        s.buffer_len
                    ),
                ));
            }
        }
        sac.buffer.len = s.buffer_len;
        sac.buffer.next = s.buffer_next;
        sac.global_step = s.global_step;
        sac.updates = s.updates;
        sac.update_debt = s.update_debt;
        sac.rng = s.rng;
        Ok((
            sac,
            json.get("extra")
                .cloned()
                .unwrap_or(serde_json::Value::Null),
        ))
    }

    pub fn param_vector(&self) -> Vec<f32> {
        [
            &self.actor_params,
            &self.q_params,
            &self.target_params,
            &self.alpha_params,
        ]
        .iter()
        .flat_map(|p| p.data.iter().copied())
        .collect()
    }

    /// For tests of the soft update: the online and target critic vectors.
    pub fn critic_vectors(&self) -> (Vec<f32>, Vec<f32>) {
        (self.q_params.data.clone(), self.target_params.data.clone())
    }
}
