//! The paper's gait MDP: observation, action, reward, episodes, and the
//! vectorised environment the learners step.

pub mod config;
pub mod etgrl;
pub mod gait_env;
pub mod observation;
pub mod reward;
pub mod rl_adapter;
pub mod termination;
pub mod vec_env;

pub use config::{
    EnvConfig, EnvLayer, Normalization, RewardConfig, RewardKind, Start, StartNoise,
    TerminationConfig,
};
pub use gait_env::{fall_reason, EndReason, EnvError, GaitEnv, Step, TrajectoryGenerator};
pub use observation::OBS_DIM;
pub use reward::{RewardTerms, Term};
pub use vec_env::{EpisodeStats, VecEnv, VecStep};
