//! PPO for continuous actions (Schulman et al. 2017; the paper's eq. 17),
//! read top to bottom as in CleanRL's `ppo_continuous_action.py`: diagonal
//! Gaussian policy with a state-independent log-std, a value network, GAE,
//! the clipped surrogate, clipped value loss, entropy bonus, minibatch
//! epochs, advantage normalisation, gradient-norm clipping, running
//! observation normalisation and return-based reward scaling.

use std::ops::Range;
use std::path::Path;

use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::checkpoint;
use super::gae::gae;
use super::mlp::{Mlp, ParamSet, Tape};
use super::nn::{rand_distr_normal, Activation};
use super::normalizer::RunningStats;
use super::optim::Adam;
use super::storage::{ExternalEpisode, Rollout, RolloutBuffer, Step};
use super::vec_env::{check_sizes, VecEnvironment};

use super::learner::{
    mlp_params, read_section, section_as, Hyperparameters, Learner, Registration,
};
use super::{RlError, R};
use crate::check::{at_least, hidden, positive_or_inf, within};

/// Every PPO hyperparameter, with its source. Defaults: CleanRL's
/// `ppo_continuous_action.py` (MuJoCo) unless noted; the paper gives none.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PpoConfig {
    /// Hidden layer sizes of actor and critic (CleanRL: 64, 64; the paper's
    /// gait networks: 256, 256).
    pub hidden: Vec<usize>,
    /// CleanRL: tanh.
    pub activation: Activation,
    /// CleanRL: 3e-4.
    pub learning_rate: f64,
    /// Linear decay of the learning rate to 0 over `total_steps` (CleanRL: on).
    pub anneal_lr: bool,
    /// Rollout length per environment (CleanRL: 2048 with 1 env).
    pub num_steps: usize,
    /// CleanRL: 0.99.
    pub gamma: f64,
    /// CleanRL: 0.95.
    pub gae_lambda: f64,
    /// CleanRL: 10.
    pub update_epochs: usize,
    /// Minibatch size (CleanRL: 2048 / 32 = 64).
    pub minibatch_size: usize,
    /// CleanRL: 0.2.
    pub clip_coef: f64,
    /// CleanRL: on.
    pub clip_vloss: bool,
    /// CleanRL: 0.
    pub ent_coef: f64,
    /// CleanRL: 0.5.
    pub vf_coef: f64,
    /// CleanRL: 0.5.
    #[serde(with = "crate::io::non_finite")]
    pub max_grad_norm: f64,
    /// CleanRL: on.
    pub norm_adv: bool,
    /// Running observation normalisation (CleanRL: gym NormalizeObservation).
    pub normalize_obs: bool,
    /// Clip of normalised observations (CleanRL: 10).
    #[serde(with = "crate::io::non_finite")]
    pub obs_clip: f64,
    /// Divide rewards by the running std of the discounted return (CleanRL:
    /// gym NormalizeReward), clipped to +-10.
    pub normalize_rewards: bool,
    /// Initial log-std of the policy (CleanRL: 0).
    pub init_log_std: f64,
    /// Adam epsilon (CleanRL: 1e-5).
    pub adam_eps: f64,
    /// Environment steps in all (over all environments): the horizon of the
    /// learning-rate decay. Set by whoever runs the learner (an experiment
    /// sets it from its own `total_steps` or `budgets`, the one place a
    /// budget is written); never written to a config file, and kept in the
    /// checkpoint's state instead. Files written before it moved out still
    /// carry it and are read as they were.
    #[serde(skip_serializing)]
    pub total_steps: u64,
}

impl Default for PpoConfig {
    fn default() -> Self {
        Self {
            hidden: vec![64, 64],
            activation: Activation::Tanh,
            learning_rate: 3e-4,
            anneal_lr: true,
            num_steps: 2048,
            gamma: 0.99,
            gae_lambda: 0.95,
            update_epochs: 10,
            minibatch_size: 64,
            clip_coef: 0.2,
            clip_vloss: true,
            ent_coef: 0.0,
            vf_coef: 0.5,
            max_grad_norm: 0.5,
            norm_adv: true,
            normalize_obs: true,
            obs_clip: 10.0,
            normalize_rewards: true,
            init_log_std: 0.0,
            adam_eps: 1e-5,
            total_steps: 1_000_000,
        }
    }
}

impl Hyperparameters for PpoConfig {
    fn check(&self) -> Result<(), String> {
        hidden("ppo.hidden", &self.hidden)?;
        at_least("ppo.num_steps", self.num_steps, 1)?;
        at_least("ppo.minibatch_size", self.minibatch_size, 1)?;
        at_least("ppo.update_epochs", self.update_epochs, 1)?;
        within(
            "ppo.learning_rate",
            self.learning_rate,
            f64::MIN_POSITIVE,
            1.0,
        )?;
        within("ppo.gamma", self.gamma, 0.0, 1.0)?;
        within("ppo.gae_lambda", self.gae_lambda, 0.0, 1.0)?;
        within("ppo.clip_coef", self.clip_coef, f64::MIN_POSITIVE, 10.0)?;
        within("ppo.ent_coef", self.ent_coef, -1e3, 1e3)?;
        within("ppo.vf_coef", self.vf_coef, 0.0, 1e3)?;
        positive_or_inf("ppo.max_grad_norm", self.max_grad_norm)?;
        positive_or_inf("ppo.obs_clip", self.obs_clip)?;
        within("ppo.init_log_std", self.init_log_std, -20.0, 5.0)?;
        within("ppo.adam_eps", self.adam_eps, f64::MIN_POSITIVE, 1.0)
    }
}

impl Learner for Ppo {
    fn kind(&self) -> &'static str {
        "ppo"
    }
    fn steps(&self) -> u64 {
        self.global_step
    }
    fn begin(&mut self, env: &mut dyn VecEnvironment, seed: u64) -> R<()> {
        Ppo::begin(self, env, seed)
    }
    fn advance(&mut self, env: &mut dyn VecEnvironment) -> R<super::learner::Metrics> {
        if self.policy_only {
            return Err(self.unsupported("training a compact final policy"));
        }
        let stats = self.iterate(env)?;
        let log_std = self.log_std();
        let std = log_std.iter().map(|&l| (l as f64).exp()).sum::<f64>() / log_std.len().max(1) as f64;
        Ok(vec![
            ("ppo/policy_loss", stats.policy_loss),
            ("ppo/value_loss", stats.value_loss),
            ("ppo/entropy", stats.entropy),
            ("ppo/approx_kl", stats.approx_kl),
            ("ppo/clip_fraction", stats.clip_fraction),
            ("ppo/learning_rate", stats.learning_rate),
            ("ppo/policy_std", std),
        ])
    }
    fn act(&self, obs: &[f32]) -> R<Vec<f32>> {
        self.act_deterministic(obs)
    }
    fn sample(&self, obs: &[f32], rng: &mut ChaCha8Rng) -> R<Vec<f32>> {
        self.sample_action(obs, rng)
    }
    fn add_external_episode(&mut self, episode: &ExternalEpisode) -> R<()> {
        Ppo::add_external_episode(self, episode)
    }
    fn save(&self, dir: &Path, extra: serde_json::Value) -> R<()> {
        Ppo::save(self, dir, extra)
    }
    fn save_policy(&self, dir: &Path, extra: serde_json::Value) -> R<()> {
        Ppo::save_policy(self, dir, extra)
    }
}

/// PPO in the learner registry (`learner::LEARNERS`).
pub const REGISTRATION: Registration = Registration {
    kind: "ppo",
    on_policy: true,
    read: |section| read_section::<PpoConfig>("ppo", section),
    build: |section, shape| {
        let mut config: PpoConfig = section_as("ppo", section)?;
        // The job's budget is the learning-rate decay's horizon.
        config.total_steps = shape.total_steps;
        let ppo = Ppo::new(
            config,
            shape.obs_dim,
            shape.action_dim,
            shape.num_envs,
            shape.seed,
        )?;
        Ok(Box::new(ppo))
    },
    memory_bytes: |section, shape| {
        let Ok(c) = section_as::<PpoConfig>("ppo", section) else {
            return 0;
        };
        let (od, ad) = (shape.obs_dim, shape.action_dim);
        let nets = mlp_params(&c.hidden, od, ad) + mlp_params(&c.hidden, od, 1);
        // The rollout (observations, actions and four scalars per step),
        // and weights, gradients and two Adam moments, f32.
        let rollout = 4 * (od + ad + 4) as u64 * (c.num_steps * shape.num_envs) as u64;
        rollout + 16 * nets
    },
    memory_key: "",
    // The slowest of docs/results/sweep's 40 PPO-family jobs (compute.md):
    // 1 003 520 learner steps in 35.0 min on one core.
    steps_per_second: 478.0,
    load: |dir, n| Ppo::load(dir, n).map(|(l, e)| (Box::new(l) as Box<dyn Learner>, e)),
};

/// Statistics of one PPO iteration.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct IterationStats {
    pub global_step: u64,
    pub policy_loss: f64,
    pub value_loss: f64,
    pub entropy: f64,
    pub approx_kl: f64,
    pub clip_fraction: f64,
    pub learning_rate: f64,
    /// Episodes finished during the rollout: (return, length).
    pub episodes: Vec<(f64, usize)>,
    /// Transitions from outside the rollout in this update (eeppo_reuse).
    pub external_transitions: usize,
}

/// The parameters a compact final policy keeps (`Ppo::save_policy`).
fn is_actor(name: &str) -> bool {
    name.starts_with("actor.")
}

/// Everything of a PPO run that a checkpoint must hold besides the weights.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct PpoState {
    config: PpoConfig,
    obs_dim: usize,
    action_dim: usize,
    num_envs: usize,
    global_step: u64,
    iteration: u64,
    adam_step: u64,
    rng: ChaCha8Rng,
    obs_stats: RunningStats,
    return_stats: RunningStats,
    discounted_returns: Vec<f64>,
    /// Transitions collected outside the rollout (eeppo_reuse's ES winner),
    /// waiting for the next update.
    #[serde(default)]
    pending: Option<Rollout>,
    /// The config's `total_steps` (not part of the config's serialised
    /// form); absent in checkpoints that kept it inside the config.
    #[serde(default)]
    total_steps: Option<u64>,
}

pub struct Ppo {
    pub config: PpoConfig,
    pub obs_dim: usize,
    pub action_dim: usize,
    pub num_envs: usize,
    /// Actor, critic, then the log-std, in one flat buffer (one optimiser,
    /// one gradient norm).
    params: ParamSet,
    actor: Mlp,
    critic: Mlp,
    log_std: Range<usize>,
    opt: Adam,
    grads: Vec<f32>,
    actor_tape: Tape,
    critic_tape: Tape,
    rng: ChaCha8Rng,
    pub obs_stats: RunningStats,
    return_stats: RunningStats,
    discounted_returns: Vec<f64>,
    pub global_step: u64,
    pub iteration: u64,
    /// The environments' current (raw) observations.
    obs: Vec<f32>,
    pending: Option<Rollout>,
    /// Loaded from a compact final policy (`save_policy`): it acts, and
    /// refuses to train (no critic, no optimiser moments).
    pub policy_only: bool,
}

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
struct Minibatch {
    rows: usize,
    obs: Vec<f32>,
    actions: Vec<f32>,
    logp: Vec<f32>,
    advantages: Vec<f32>,
    returns: Vec<f32>,
    values: Vec<f32>,
}

impl Minibatch {
    fn gather(&mut self, r: &Rollout, index: &[u32], od: usize, ad: usize, norm_adv: bool) {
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
fn critic_minibatch(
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
    pub fn new(
        config: PpoConfig,
        obs_dim: usize,
        action_dim: usize,
        num_envs: usize,
        seed: u64,
    ) -> R<Self> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut params = ParamSet::default();
        let sizes = |out: usize| [vec![obs_dim], config.hidden.clone(), vec![out]].concat();
        let actor = Mlp::new(
            &mut params,
            "actor",
            &sizes(action_dim),
            config.activation,
            0.01,
            &mut rng,
        );
        let critic = Mlp::new(
            &mut params,
            "critic",
            &sizes(1),
            config.activation,
            1.0,
            &mut rng,
        );
        let log_std = params.add(
            "actor.log_std",
            &[action_dim],
            vec![config.init_log_std as f32; action_dim],
        );
        let opt = Adam::new(&params, config.learning_rate, config.adam_eps);
        Ok(Self {
            obs_stats: RunningStats::new(obs_dim),
            return_stats: RunningStats::new(1),
            discounted_returns: vec![0.0; num_envs],
            config,
            obs_dim,
            action_dim,
            num_envs,
            grads: vec![0.0; params.len()],
            params,
            actor,
            critic,
            log_std,
            opt,
            actor_tape: Tape::default(),
            critic_tape: Tape::default(),
            rng,
            global_step: 0,
            iteration: 0,
            obs: Vec::new(),
            pending: None,
            policy_only: false,
        })
    }

    fn normalized(&self, raw: &[f32]) -> Vec<f32> {
        let mut x = raw.to_vec();
        if self.config.normalize_obs {
            self.obs_stats.normalize(&mut x, self.config.obs_clip);
        }
        x
    }

    fn means(&self, obs_norm: &[f32]) -> Vec<f32> {
        let rows = obs_norm.len() / self.obs_dim;
        self.actor
            .infer(&self.params.data[self.actor.span()], obs_norm, rows)
    }

    fn values(&self, obs_norm: &[f32]) -> Vec<f32> {
        let rows = obs_norm.len() / self.obs_dim;
        self.critic
            .infer(&self.params.data[self.critic.span()], obs_norm, rows)
    }

    fn log_std(&self) -> &[f32] {
        &self.params.data[self.log_std.clone()]
    }

    /// The deterministic action (the policy mean) for raw observations, one
    /// row per environment.
    pub fn act_deterministic(&self, raw_obs: &[f32]) -> R<Vec<f32>> {
        if !raw_obs.len().is_multiple_of(self.obs_dim) {
            return Err(RlError::Shape(format!(
                "PPO: {} observation values are not rows of {}",
                raw_obs.len(),
                self.obs_dim
            )));
        }
        Ok(self.means(&self.normalized(raw_obs)))
    }

    /// A stochastic action for one raw observation, sampled with `rng` (not
    /// PPO's own stream, so that callers in parallel stay deterministic).
    pub fn sample_action(&self, raw_obs: &[f32], rng: &mut ChaCha8Rng) -> R<Vec<f32>> {
        let mean = self.act_deterministic(raw_obs)?;
        let log_std = self.log_std();
        let noise = rand_distr_normal(rng, self.action_dim);
        Ok((0..self.action_dim)
            .map(|j| mean[j] + (log_std[j] as f64).exp() as f32 * noise[j] as f32)
            .collect())
    }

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
            let scale = (self.return_stats.var[0] + 1e-8).sqrt();
            for r in rewards.iter_mut() {
                *r = ((*r as f64) / scale).clamp(-10.0, 10.0) as f32;
            }
        }
        let final_value = if ep.terminated {
            0.0
        } else {
            self.values(&self.normalized(&ep.final_obs))[0]
        };
        let mut term = vec![false; steps];
        let mut trunc = vec![false; steps];
        let mut trunc_val = vec![0f32; steps];
        if ep.terminated {
            term[steps - 1] = true;
        } else {
            trunc[steps - 1] = true;
            trunc_val[steps - 1] = final_value;
        }
        let (advantages, returns) = gae(
            1,
            &rewards,
            &values,
            &term,
            &trunc,
            &trunc_val,
            &[final_value],
            self.config.gamma,
            self.config.gae_lambda,
        );
        self.pending
            .get_or_insert_with(Rollout::default)
            .append(Rollout {
                obs,
                actions,
                logp,
                values,
                advantages,
                returns,
            });
        Ok(())
    }

    /// Transitions queued for the next update.
    pub fn pending_transitions(&self) -> usize {
        self.pending.as_ref().map_or(0, Rollout::len)
    }

    /// Starts (or restarts, after a checkpoint boundary) the environments.
    pub fn begin(&mut self, env: &mut dyn VecEnvironment, seed: u64) -> R<()> {
        check_sizes(env, "PPO", self.num_envs, self.obs_dim, self.action_dim)?;
        self.obs = env.reset(seed)?;
        self.discounted_returns = vec![0.0; self.num_envs];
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
        let mut stats = IterationStats::default();
        // Learning-rate annealing (CleanRL): linear in the iteration, from 1
        // down to 1/iterations on the last one. The runner stops at the
        // first iteration that reaches total_steps, so there are
        // ceil(total / batch) iterations; counting floor() of them ran the
        // last one at learning rate 0.
        let total_iters = self.config.total_steps.div_ceil((n * t) as u64).max(1);
        let frac = 1.0 - (self.iteration as f64 / total_iters as f64).min(1.0);
        self.opt.lr = if self.config.anneal_lr {
            frac * self.config.learning_rate
        } else {
            self.config.learning_rate
        };
        stats.learning_rate = self.opt.lr;

        // ---- rollout ----
        let mut buffer = RolloutBuffer::new(t, n, od, ad);
        let log_std = self.log_std().to_vec();
        for _ in 0..t {
            if self.config.normalize_obs {
                self.obs_stats.update(&self.obs);
            }
            let obs_norm = self.normalized(&self.obs);
            let mean = self.means(&obs_norm);
            let noise = rand_distr_normal(&mut self.rng, n * ad);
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
            self.global_step += n as u64;
            let mut rewards = tr.rewards.clone();
            if self.config.normalize_rewards {
                for (i, r) in rewards.iter_mut().enumerate() {
                    self.discounted_returns[i] =
                        self.discounted_returns[i] * self.config.gamma + *r as f64;
                }
                let returns: Vec<f32> = self.discounted_returns.iter().map(|&x| x as f32).collect();
                self.return_stats.update(&returns);
                let scale = (self.return_stats.var[0] + 1e-8).sqrt();
                for r in rewards.iter_mut() {
                    *r = ((*r as f64) / scale).clamp(-10.0, 10.0) as f32;
                }
            }
            let mut truncation_values = vec![0f32; n];
            for (i, value) in truncation_values.iter_mut().enumerate() {
                if tr.terminated[i] || tr.truncated[i] {
                    self.discounted_returns[i] = 0.0;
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
        }
        let last_values = self.values(&self.normalized(&self.obs));
        let mut rollout = buffer.finish(&last_values, self.config.gamma, self.config.gae_lambda);
        // eeppo_reuse: the ES winner's episode, collected with this same
        // policy (no update since), joins the batch.
        if let Some(p) = self.pending.take() {
            stats.external_transitions = p.len();
            rollout.append(p);
        }
        self.update(&rollout, &mut stats)?;
        self.iteration += 1;
        stats.global_step = self.global_step;
        Ok(stats)
    }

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
            index.shuffle(&mut self.rng);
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
                        context: format!(" (iteration {})", self.iteration),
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
                let squares = super::kernels::sum_squares(&self.params.data);
                if !(norm.is_finite() && squares.is_finite()) {
                    return Err(RlError::Diverged {
                        learner: "PPO",
                        // A non-finite norm skipped the step (the counter too).
                        update: self.opt.step + u64::from(!norm.is_finite()),
                        context: format!(" (iteration {})", self.iteration),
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

    /// The parameters: actor, critic, then the log-std.
    pub fn params(&self) -> &ParamSet {
        &self.params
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

    fn state(&self) -> PpoState {
        PpoState {
            config: self.config.clone(),
            obs_dim: self.obs_dim,
            action_dim: self.action_dim,
            num_envs: self.num_envs,
            global_step: self.global_step,
            iteration: self.iteration,
            adam_step: self.opt.step,
            rng: self.rng.clone(),
            obs_stats: self.obs_stats.clone(),
            return_stats: self.return_stats.clone(),
            discounted_returns: self.discounted_returns.clone(),
            pending: self.pending.clone(),
            total_steps: Some(self.config.total_steps),
        }
    }

    /// Saves weights, optimiser moments and state (atomically). Call at an
    /// iteration boundary; the run continues after `begin` with the boundary
    /// seed, in the saved run and in the resumed one alike.
    pub fn save(&self, dir: &Path, extra: serde_json::Value) -> R<()> {
        let mut tensors = self.params.tensors(&self.params.data, "", "");
        tensors.extend(self.opt.state_tensors(&self.params, "adam"));
        let mut state =
            serde_json::to_value(self.state()).map_err(|err| RlError::checkpoint(dir, err))?;
        state["extra"] = extra;
        state[checkpoint::LEARNER_KEY] = "ppo".into();
        checkpoint::save(dir, &tensors, &state)
    }

    /// Saves what acting needs: the actor (and its log-std) and the
    /// observation normaliser; no critic, no optimiser moments.
    pub fn save_policy(&self, dir: &Path, extra: serde_json::Value) -> R<()> {
        let tensors = self
            .params
            .tensors_where(&self.params.data, "", "", &is_actor);
        let mut state =
            serde_json::to_value(self.state()).map_err(|err| RlError::checkpoint(dir, err))?;
        state["extra"] = extra;
        state[checkpoint::LEARNER_KEY] = "ppo".into();
        state[checkpoint::POLICY_ONLY_KEY] = true.into();
        checkpoint::save(dir, &tensors, &state)
    }

    /// Rebuilds a PPO from a checkpoint; `config` must match the saved one
    /// in every network size. Returns the `extra` value saved with it.
    pub fn load(dir: &Path, num_envs: usize) -> R<(Self, serde_json::Value)> {
        let (tensors, state_json) = checkpoint::load(dir)?;
        let state: PpoState = checkpoint::parse_state(dir, &state_json)?;
        checkpoint::check_num_envs(dir, state.num_envs, num_envs)?;
        let mut config = state.config.clone();
        config.total_steps = state.total_steps.unwrap_or(config.total_steps);
        let mut ppo = Ppo::new(config, state.obs_dim, state.action_dim, num_envs, 0)?;
        ppo.policy_only = checkpoint::is_policy_only(&state_json);
        let keep: &dyn Fn(&str) -> bool = if ppo.policy_only {
            &is_actor
        } else {
            &|_| true
        };
        let mut data = std::mem::take(&mut ppo.params.data);
        ppo.params
            .restore_where(&mut data, &tensors, "", "", dir, keep)?;
        ppo.params.data = data;
        if !ppo.policy_only {
            ppo.opt
                .load_state(&ppo.params, "adam", &tensors, state.adam_step, dir)?;
        }
        ppo.global_step = state.global_step;
        ppo.iteration = state.iteration;
        ppo.rng = state.rng;
        ppo.obs_stats = state.obs_stats;
        ppo.return_stats = state.return_stats;
        ppo.discounted_returns = state.discounted_returns;
        ppo.pending = state.pending;
        Ok((
            ppo,
            state_json
                .get("extra")
                .cloned()
                .unwrap_or(serde_json::Value::Null),
        ))
    }

    /// Parameter values, for tests and diagnostics.
    pub fn param_vector(&self) -> Vec<f32> {
        self.params.data.clone()
    }
}
