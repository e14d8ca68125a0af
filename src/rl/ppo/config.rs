//! PPO's hyperparameters, each with its source.

use serde::{Deserialize, Serialize};

use crate::check::{ConfigError, at_least, hidden, positive_or_inf, within};
use crate::rl::learner::Hyperparameters;
use crate::rl::nn::Activation;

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
    fn check(&self) -> Result<(), ConfigError> {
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
