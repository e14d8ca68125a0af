//! PPO for continuous actions (Schulman et al. 2017; the paper's eq. 17),
//! read top to bottom as in CleanRL's `ppo_continuous_action.py`: diagonal
//! Gaussian policy with a state-independent log-std, a value network, GAE,
//! the clipped surrogate, clipped value loss, entropy bonus, minibatch
//! epochs, advantage normalisation, gradient-norm clipping, running
//! observation normalisation and return-based reward scaling.

mod config;
mod refit;
mod rollout;
mod state;
mod update;

pub use config::PpoConfig;
pub use state::Progress;
pub use update::surrogate_and_grad;

use std::ops::Range;
use std::path::Path;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::export::{Normalizer, PolicyExport};
use super::learner::{mlp_params, read_section, section_as, Learner, Registration};
use super::mlp::{Mlp, ParamSet, Tape};
use super::nn::rand_distr_normal;
use super::normalizer::RunningStats;
use super::optim::Adam;
use super::storage::ExternalEpisode;
use super::vec_env::VecEnvironment;
use super::{RlError, R};

impl Learner for Ppo {
    fn kind(&self) -> &'static str {
        "ppo"
    }
    fn steps(&self) -> u64 {
        self.progress.global_step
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
    fn refit_critic(
        &mut self,
        env: &mut dyn VecEnvironment,
        rollouts: usize,
    ) -> R<super::learner::CriticRefit> {
        Ppo::refit_critic(self, env, rollouts)
    }
    fn save(&self, dir: &Path, extra: serde_json::Value) -> R<()> {
        Ppo::save(self, dir, extra)
    }
    fn save_policy(&self, dir: &Path, extra: serde_json::Value) -> R<()> {
        Ppo::save_policy(self, dir, extra)
    }
    fn export(&self) -> R<PolicyExport> {
        let normalizer = self.config.normalize_obs.then(|| Normalizer {
            mean: self.progress.obs_stats.mean.clone(),
            var: self.progress.obs_stats.var.clone(),
            clip: self.config.obs_clip,
        });
        Ok(PolicyExport {
            learner: "ppo",
            normalizer,
            layers: self
                .actor
                .layer_arrays(&self.params.data[self.actor.span()]),
            activation: self.config.activation,
            squash: false,
            action_dim: self.action_dim,
        })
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
    /// Counters, streams and statistics: what training changes besides
    /// the weights and Adam's moments, checkpointed whole.
    pub progress: Progress,
    /// The environments' current (raw) observations.
    obs: Vec<f32>,
    /// Loaded from a compact final policy (`save_policy`): it acts, and
    /// refuses to train (no critic, no optimiser moments).
    pub policy_only: bool,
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
            progress: Progress {
                global_step: 0,
                iteration: 0,
                rng,
                obs_stats: RunningStats::new(obs_dim),
                return_stats: RunningStats::new(1),
                discounted_returns: vec![0.0; num_envs],
                pending: None,
            },
            obs: Vec::new(),
            policy_only: false,
        })
    }

    fn normalized(&self, raw: &[f32]) -> Vec<f32> {
        let mut x = raw.to_vec();
        if self.config.normalize_obs {
            self.progress.obs_stats.normalize(&mut x, self.config.obs_clip);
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

    /// The parameters: actor, critic, then the log-std.
    pub fn params(&self) -> &ParamSet {
        &self.params
    }

    /// Parameter values, for tests and diagnostics.
    pub fn param_vector(&self) -> Vec<f32> {
        self.params.data.clone()
    }
}
