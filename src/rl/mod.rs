//! Learners (CPU, f32): networks with a hand-written backward pass
//! (`mlp`, checked against candle's autograd in tests/reference), PPO, SAC, rollout
//! and replay storage, safetensors checkpoints, and small control tasks to
//! prove them on.

pub mod checkpoint;
pub mod export;
pub mod gae;
pub mod kernels;
pub mod learner;
pub mod mlp;
pub mod nn;
pub mod normalizer;
pub mod optim;
pub mod storage;
pub mod tasks;
pub mod tensors;
pub mod vec_env;

/// Declares each learner's module (its folder, with a `REGISTRATION`) and
/// lists them in `LEARNERS`: adding a learner is its folder and its name
/// here.
macro_rules! learners {
    ($($learner:ident),+) => {
        $(pub mod $learner;)+
        /// Every learner gaitlab has, in the order `learners!` names them.
        pub const LEARNERS: &[learner::Registration] = &[$($learner::REGISTRATION),+];
    };
}

#[cfg(not(test))]
learners!(ppo, sac);
// The unit tests add the toy learner (src/rl/toy/), to show that a new
// learner's arms reach every table apart.
#[cfg(test)]
learners!(ppo, sac, toy);

pub use learner::Learner;
pub use ppo::{Ppo, PpoConfig};
pub use sac::{Sac, SacConfig};
pub use vec_env::{Transition, VecEnvironment};

use std::path::{Path, PathBuf};

/// What a learner reports when it cannot go on; each names what failed.
#[derive(Debug, thiserror::Error)]
pub enum RlError {
    /// A non-finite loss, caught before the optimiser step: the weights
    /// and the last checkpoint stay good.
    #[error(
        "{learner} diverged at update {update}{context}: {detail}; likely {likely} too large, \
         or a non-finite reward or observation"
    )]
    Diverged {
        learner: &'static str,
        update: u64,
        /// Where in the run (" (iteration 3)"), or empty.
        context: String,
        /// Which loss and its value.
        detail: String,
        /// The config key (and value) most likely at fault.
        likely: String,
    },
    /// A checkpoint that cannot be written, read, or matched to the config.
    #[error("checkpoint {}: {message}", path.display())]
    Checkpoint { path: PathBuf, message: String },
    /// Data of the wrong size or shape for the learner.
    #[error("{0}")]
    Shape(String),
    /// The environment's own error, passed through.
    #[error("{0}")]
    Env(#[source] vec_env::EnvFailure),
}

impl RlError {
    pub fn checkpoint(path: &Path, message: impl std::fmt::Display) -> Self {
        RlError::Checkpoint {
            path: path.to_path_buf(),
            message: message.to_string(),
        }
    }
}

impl From<vec_env::EnvFailure> for RlError {
    fn from(e: vec_env::EnvFailure) -> Self {
        RlError::Env(e)
    }
}

pub type R<T> = Result<T, RlError>;
