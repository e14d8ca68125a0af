//! A learner's deterministic policy as plain arrays, for use outside
//! gaitlab (`gaitlab export`; python/gaitlab/policy.py reads them):
//!
//! z = clip((x - mean) / sqrt(var + 1e-8), -clip, clip) (f64, from the f32
//! observation; no normaliser: z = x), then the MLP in f32 (hidden layers
//! with the activation, a linear output), then the action: the first
//! `action_dim` outputs, through tanh when `squash` (SAC), as they are
//! otherwise (PPO's mean).

use super::nn::Activation;
pub use super::normalizer::VAR_EPS;
use super::tensors::Array;

/// The observation normaliser's statistics.
#[derive(Debug, Clone, PartialEq)]
pub struct Normalizer {
    pub mean: Vec<f64>,
    pub var: Vec<f64>,
    pub clip: f64,
}

#[derive(Debug, Clone)]
pub struct PolicyExport {
    /// The learner's kind (`ppo`, `sac`).
    pub learner: &'static str,
    pub normalizer: Option<Normalizer>,
    /// Each layer's weight (outputs x inputs) and bias, input layer first.
    pub layers: Vec<(Array, Array)>,
    pub activation: Activation,
    pub squash: bool,
    pub action_dim: usize,
}
