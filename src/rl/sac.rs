//! Soft actor-critic (Haarnoja et al. 2018), as ETG-RL's baseline: a
//! tanh-squashed Gaussian actor, twin Q networks with soft-updated targets,
//! a fixed or automatically tuned temperature, a bounded replay buffer of f32
//! rows, random warm-up steps, and a configurable update-to-data ratio.

use std::collections::HashMap;
use std::path::Path;

use candle_core::{Device, Tensor, D};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::checkpoint;
use super::nn::{rand_distr_normal, Activation, Mlp, Params};
use super::optim::Adam;
use super::vec_env::{check_sizes, VecEnvironment};

use super::{e, R};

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
    pub total_steps: u64,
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
            total_steps: 1_000_000,
        }
    }
}

/// log(1 - tanh(u)^2), computed stably as 2 (ln 2 - u - softplus(-2u)).
pub fn log_one_minus_tanh_sq(u: &Tensor) -> candle_core::Result<Tensor> {
    let x = (u * -2.0)?;
    let softplus = (x.relu()? + ((x.abs()?.neg()?.exp()? + 1.0)?.log()?))?;
    ((u.neg()? - softplus)? + 2f64.ln())? * 2.0
}

/// Log-probability of the squashed action tanh(u) when u ~ N(mean, std):
/// sum over dimensions of log N(u) - log(1 - tanh(u)^2).
pub fn squashed_log_prob(
    u: &Tensor,
    mean: &Tensor,
    log_std: &Tensor,
) -> candle_core::Result<Tensor> {
    let gauss = super::ppo::gaussian_log_prob_per_dim(u, mean, log_std)?;
    (gauss - log_one_minus_tanh_sq(u)?)?.sum(D::Minus1)
}

/// A bounded ring buffer of transitions as f32 rows:
/// [obs, action, reward, next_obs, terminated].
pub struct ReplayBuffer {
    pub obs_dim: usize,
    pub action_dim: usize,
    pub capacity: usize,
    data: Vec<f32>,
    len: usize,
    next: usize,
}

impl ReplayBuffer {
    pub fn new(obs_dim: usize, action_dim: usize, capacity: usize) -> Self {
        Self {
            obs_dim,
            action_dim,
            capacity,
            data: Vec::new(),
            len: 0,
            next: 0,
        }
    }

    pub fn row_width(&self) -> usize {
        2 * self.obs_dim + self.action_dim + 2
    }

    /// Bytes the buffer holds when full.
    pub fn full_bytes(&self) -> usize {
        self.capacity * self.row_width() * std::mem::size_of::<f32>()
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    pub fn push(
        &mut self,
        obs: &[f32],
        action: &[f32],
        reward: f32,
        next_obs: &[f32],
        terminated: bool,
    ) {
        let w = self.row_width();
        if self.data.len() < self.capacity * w && self.next * w == self.data.len() {
            self.data.resize((self.next + 1) * w, 0.0);
        }
        let row = &mut self.data[self.next * w..(self.next + 1) * w];
        let (o, rest) = row.split_at_mut(self.obs_dim);
        o.copy_from_slice(obs);
        let (a, rest) = rest.split_at_mut(self.action_dim);
        a.copy_from_slice(action);
        rest[0] = reward;
        rest[1..1 + self.obs_dim].copy_from_slice(next_obs);
        rest[1 + self.obs_dim] = if terminated { 1.0 } else { 0.0 };
        self.next = (self.next + 1) % self.capacity;
        self.len = (self.len + 1).min(self.capacity);
    }

    /// A batch of rows as a (batch, width) tensor.
    fn sample(&self, batch: usize, rng: &mut ChaCha8Rng) -> R<Tensor> {
        let w = self.row_width();
        let mut rows = Vec::with_capacity(batch * w);
        for _ in 0..batch {
            let i = rng.gen_range(0..self.len);
            rows.extend_from_slice(&self.data[i * w..(i + 1) * w]);
        }
        Tensor::from_vec(rows, (batch, w), &Device::Cpu).map_err(e)
    }
}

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

pub struct Sac {
    pub config: SacConfig,
    pub obs_dim: usize,
    pub action_dim: usize,
    pub num_envs: usize,
    actor_params: Params,
    q_params: Params,
    target_params: Params,
    alpha_params: Params,
    actor: Mlp,
    q1: Mlp,
    q2: Mlp,
    q1_target: Mlp,
    q2_target: Mlp,
    actor_opt: Adam,
    q_opt: Adam,
    alpha_opt: Adam,
    pub buffer: ReplayBuffer,
    rng: ChaCha8Rng,
    pub global_step: u64,
    pub updates: u64,
    update_debt: f64,
    obs: Vec<f32>,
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
            Params::default(),
            Params::default(),
            Params::default(),
            Params::default(),
        );
        let act = config.activation;
        let actor = Mlp::new(
            &mut ap,
            "actor",
            &sizes(obs_dim, 2 * action_dim),
            act,
            0.01,
            &mut rng,
        )
        .map_err(e)?;
        let q_sizes = sizes(obs_dim + action_dim, 1);
        let mut q_net =
            |p: &mut Params, name: &str| Mlp::new(p, name, &q_sizes, act, 1.0, &mut rng).map_err(e);
        let (q1, q2) = (q_net(&mut qp, "q1")?, q_net(&mut qp, "q2")?);
        // Targets start as copies of the online critics.
        let (q1_target, q2_target) = (q_net(&mut tp, "q1")?, q_net(&mut tp, "q2")?);
        tp.copy_from(&qp).map_err(e)?;
        alp.add(
            "log_alpha",
            Tensor::new(&[config.alpha.ln() as f32], &Device::Cpu).map_err(e)?,
        )
        .map_err(e)?;
        let lr = config.learning_rate;
        Ok(Self {
            actor_opt: Adam::new(&ap, lr, 1e-8).map_err(e)?,
            q_opt: Adam::new(&qp, lr, 1e-8).map_err(e)?,
            alpha_opt: Adam::new(&alp, lr, 1e-8).map_err(e)?,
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
            q1_target,
            q2_target,
            rng,
            global_step: 0,
            updates: 0,
            update_debt: 0.0,
            obs: Vec::new(),
        })
    }

    fn log_alpha(&self) -> Tensor {
        self.alpha_params.vars["log_alpha"].as_tensor().clone()
    }

    pub fn alpha(&self) -> f64 {
        self.log_alpha()
            .to_vec1::<f32>()
            .map(|v| (v[0] as f64).exp())
            .unwrap_or(f64::NAN)
    }

    /// Mean and clamped log-std of the pre-squash Gaussian.
    fn policy(&self, obs: &Tensor) -> candle_core::Result<(Tensor, Tensor)> {
        let out = self.actor.forward(obs)?;
        let mean = out.narrow(1, 0, self.action_dim)?;
        let log_std = out
            .narrow(1, self.action_dim, self.action_dim)?
            .clamp(self.config.log_std_min, self.config.log_std_max)?;
        Ok((mean, log_std))
    }

    /// A reparameterised squashed sample and its log-probability.
    fn sample_action(&mut self, obs: &Tensor) -> R<(Tensor, Tensor)> {
        let (mean, log_std) = self.policy(obs).map_err(e)?;
        let n = mean.dims()[0] * self.action_dim;
        let noise: Vec<f32> = rand_distr_normal(&mut self.rng, n)
            .into_iter()
            .map(|x| x as f32)
            .collect();
        let eps = Tensor::from_vec(noise, mean.dims(), &Device::Cpu).map_err(e)?;
        let u = (&mean + (log_std.exp().map_err(e)? * eps).map_err(e)?).map_err(e)?;
        let logp = squashed_log_prob(&u, &mean, &log_std).map_err(e)?;
        Ok((u.tanh().map_err(e)?, logp))
    }

    fn q(net: &Mlp, obs: &Tensor, act: &Tensor) -> candle_core::Result<Tensor> {
        net.forward(&Tensor::cat(&[obs, act], 1)?)?.flatten_all()
    }

    /// The deterministic action tanh(mean), one row per environment.
    pub fn act_deterministic(&self, obs: &[f32]) -> R<Vec<f32>> {
        let x = Tensor::from_slice(obs, (obs.len() / self.obs_dim, self.obs_dim), &Device::Cpu)
            .map_err(e)?;
        let (mean, _) = self.policy(&x).map_err(e)?;
        mean.tanh()
            .map_err(e)?
            .flatten_all()
            .map_err(e)?
            .to_vec1::<f32>()
            .map_err(e)
    }

    pub fn begin(&mut self, env: &mut dyn VecEnvironment, seed: u64) -> R<()> {
        check_sizes(env, "SAC", self.num_envs, self.obs_dim, self.action_dim)?;
        self.obs = env.reset(seed)?;
        Ok(())
    }

    /// One gradient update from a sampled batch.
    pub fn update(&mut self) -> R<(f64, f64)> {
        let (od, ad) = (self.obs_dim, self.action_dim);
        let b = self.buffer.sample(self.config.batch_size, &mut self.rng)?;
        let obs = b.narrow(1, 0, od).map_err(e)?;
        let act = b.narrow(1, od, ad).map_err(e)?;
        let rew = b
            .narrow(1, od + ad, 1)
            .map_err(e)?
            .flatten_all()
            .map_err(e)?;
        let next = b.narrow(1, od + ad + 1, od).map_err(e)?;
        let done = b
            .narrow(1, 2 * od + ad + 1, 1)
            .map_err(e)?
            .flatten_all()
            .map_err(e)?;
        let alpha = self.alpha();
        // Critic: y = r + gamma (1 - done) (min Q'(s', a') - alpha logp(a'|s')).
        let (next_act, next_logp) = self.sample_action(&next)?;
        let q1t = Self::q(&self.q1_target, &next, &next_act).map_err(e)?;
        let q2t = Self::q(&self.q2_target, &next, &next_act).map_err(e)?;
        let soft = (q1t.minimum(&q2t).map_err(e)? - (next_logp * alpha).map_err(e)?).map_err(e)?;
        let not_done = (done.neg().map_err(e)? + 1.0).map_err(e)?;
        let y = (rew + (not_done * soft).map_err(e)? * self.config.gamma)
            .map_err(e)?
            .detach();
        let q1 = Self::q(&self.q1, &obs, &act).map_err(e)?;
        let q2 = Self::q(&self.q2, &obs, &act).map_err(e)?;
        let critic_loss = ((&q1 - &y)
            .map_err(e)?
            .sqr()
            .map_err(e)?
            .mean_all()
            .map_err(e)?
            + (&q2 - &y)
                .map_err(e)?
                .sqr()
                .map_err(e)?
                .mean_all()
                .map_err(e)?)
        .map_err(e)?;
        let update = self.updates + 1;
        let diverged = move |what: &str, loss: &Tensor, key: &str| -> R<()> {
            let v = loss.to_scalar::<f32>().map_err(e)?;
            if v.is_finite() {
                return Ok(());
            }
            Err(format!(
                "SAC diverged at update {update}: the {what} loss is {v}; likely {key} too large, \
                 or a non-finite reward or observation"
            ))
        };
        diverged(
            "critic",
            &critic_loss,
            &format!("sac.learning_rate ({})", self.config.learning_rate),
        )?;
        let grads = critic_loss.backward().map_err(e)?;
        self.q_opt.step(&grads, None).map_err(e)?;
        // Actor: alpha logp - min Q(s, a), a ~ pi.
        let (new_act, logp) = self.sample_action(&obs)?;
        let q1p = Self::q(&self.q1, &obs, &new_act).map_err(e)?;
        let q2p = Self::q(&self.q2, &obs, &new_act).map_err(e)?;
        let actor_loss = ((&logp * alpha).map_err(e)? - q1p.minimum(&q2p).map_err(e)?)
            .map_err(e)?
            .mean_all()
            .map_err(e)?;
        diverged(
            "actor",
            &actor_loss,
            &format!(
                "sac.learning_rate ({}) or sac.alpha ({})",
                self.config.learning_rate, self.config.alpha
            ),
        )?;
        let grads = actor_loss.backward().map_err(e)?;
        self.actor_opt.step(&grads, None).map_err(e)?;
        if self.config.auto_alpha {
            let target = -(self.action_dim as f64);
            let la = self.log_alpha();
            let alpha_loss = (la
                .broadcast_mul(&(logp.detach() + target).map_err(e)?)
                .map_err(e)?
                .mean_all()
                .map_err(e)?
                * -1.0)
                .map_err(e)?;
            let grads = alpha_loss.backward().map_err(e)?;
            self.alpha_opt.step(&grads, None).map_err(e)?;
        }
        self.target_params
            .soft_update(&self.q_params, self.config.tau)
            .map_err(e)?;
        self.updates += 1;
        Ok((
            critic_loss.to_scalar::<f32>().map_err(e)? as f64,
            actor_loss.to_scalar::<f32>().map_err(e)? as f64,
        ))
    }

    /// One step of every environment (random before `learning_starts`),
    /// stored, then the updates it pays for.
    pub fn step(&mut self, env: &mut dyn VecEnvironment) -> R<SacStats> {
        let (n, ad) = (self.num_envs, self.action_dim);
        let actions: Vec<f32> = if self.global_step < self.config.learning_starts {
            (0..n * ad)
                .map(|_| self.rng.gen_range(-1.0f32..1.0))
                .collect()
        } else {
            let x = Tensor::from_slice(&self.obs, (n, self.obs_dim), &Device::Cpu).map_err(e)?;
            let (a, _) = self.sample_action(&x)?;
            a.flatten_all().map_err(e)?.to_vec1::<f32>().map_err(e)?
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

    pub fn save(&self, dir: &Path, extra: serde_json::Value) -> R<()> {
        let mut tensors: HashMap<String, Tensor> = HashMap::new();
        for (prefix, p) in [
            ("actor", &self.actor_params),
            ("q", &self.q_params),
            ("target", &self.target_params),
            ("alpha", &self.alpha_params),
        ] {
            for (k, v) in &p.vars {
                tensors.insert(format!("{prefix}/{k}"), v.as_tensor().clone());
            }
        }
        tensors.extend(self.actor_opt.state_tensors("adam_actor"));
        tensors.extend(self.q_opt.state_tensors("adam_q"));
        tensors.extend(self.alpha_opt.state_tensors("adam_alpha"));
        let w = self.buffer.row_width();
        if self.buffer.len > 0 {
            let rows = self.buffer.data.len() / w;
            tensors.insert(
                "replay".into(),
                Tensor::from_slice(&self.buffer.data, (rows, w), &Device::Cpu).map_err(e)?,
            );
        }
        let state = SacState {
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
        };
        let mut json = serde_json::to_value(state).map_err(e)?;
        json["extra"] = extra;
        json[checkpoint::LEARNER_KEY] = "sac".into();
        checkpoint::save(dir, &tensors, &json)
    }

    pub fn load(dir: &Path, num_envs: usize) -> R<(Self, serde_json::Value)> {
        let (tensors, json) = checkpoint::load(dir)?;
        let s: SacState = checkpoint::parse_state(dir, &json)?;
        checkpoint::check_num_envs(dir, s.num_envs, num_envs)?;
        let mut sac = Sac::new(s.config.clone(), s.obs_dim, s.action_dim, num_envs, 0)?;
        for (prefix, p) in [
            ("actor", &sac.actor_params),
            ("q", &sac.q_params),
            ("target", &sac.target_params),
            ("alpha", &sac.alpha_params),
        ] {
            let sub: HashMap<String, Tensor> = tensors
                .iter()
                .filter_map(|(k, v)| {
                    k.strip_prefix(&format!("{prefix}/"))
                        .map(|n| (n.to_string(), v.clone()))
                })
                .collect();
            checkpoint::restore_params(p, &sub, dir)?;
        }
        let wrap = |m: String| format!("checkpoint {}: {m}", dir.display());
        sac.actor_opt
            .load_state("adam_actor", &tensors, s.adam_steps[0])
            .map_err(wrap)?;
        sac.q_opt
            .load_state("adam_q", &tensors, s.adam_steps[1])
            .map_err(wrap)?;
        sac.alpha_opt
            .load_state("adam_alpha", &tensors, s.adam_steps[2])
            .map_err(wrap)?;
        if s.buffer_len > 0 {
            let t = tensors
                .get("replay")
                .ok_or_else(|| format!("checkpoint {}: missing tensor 'replay'", dir.display()))?;
            sac.buffer.data = t.flatten_all().map_err(e)?.to_vec1::<f32>().map_err(e)?;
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
        .flat_map(|p| p.flat())
        .collect()
    }

    /// For tests of the soft update: the online and target critic vectors.
    pub fn critic_vectors(&self) -> (Vec<f32>, Vec<f32>) {
        (self.q_params.flat(), self.target_params.flat())
    }
}
