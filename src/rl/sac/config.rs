//! SAC's hyperparameters, each with its source.

use serde::{Deserialize, Serialize};

use crate::check::{ConfigError, at_least, hidden, within};
use crate::rl::learner::Hyperparameters;
use crate::rl::nn::Activation;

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
    fn check(&self) -> Result<(), ConfigError> {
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
