//! Learners (CPU, f32): networks with a hand-written backward pass
//! (`mlp`, checked against candle's autograd in `nn`), PPO, SAC, rollout
//! and replay storage, safetensors checkpoints, and small control tasks to
//! prove them on.

pub mod checkpoint;
pub mod gae;
pub mod kernels;
pub mod mlp;
pub mod nn;
pub mod normalizer;
pub mod optim;
pub mod ppo;
pub mod sac;
pub mod tasks;
pub mod vec_env;

pub use ppo::{Ppo, PpoConfig};
pub use sac::{Sac, SacConfig};
pub use vec_env::{Transition, VecEnvironment};

/// The learners report errors as strings naming what failed.
pub(crate) type R<T> = Result<T, String>;

pub(crate) fn e<E: std::fmt::Display>(err: E) -> String {
    err.to_string()
}
