//! The vectorised-environment interface the learners use. `GaitEnv`'s
//! VecEnv and the small control tasks implement it.

/// One step of N environments. `obs` is after auto-reset; `final_obs[i]`
/// is the last observation of an episode that ended in this step (learners
/// bootstrap from it on truncation, never on termination).
#[derive(Debug, Clone, Default)]
pub struct Transition {
    pub obs: Vec<f32>,
    pub rewards: Vec<f32>,
    pub terminated: Vec<bool>,
    pub truncated: Vec<bool>,
    pub final_obs: Vec<Option<Vec<f32>>>,
    /// Episodes that ended in this step: (return, length).
    pub episodes: Vec<(f64, usize)>,
}

/// An environment's own error, kept with its type behind the box (gaitlab's
/// environments give an `env::EnvError`).
pub type EnvFailure = Box<dyn std::error::Error + Send + Sync>;

pub trait VecEnvironment {
    fn num_envs(&self) -> usize;
    fn obs_dim(&self) -> usize;
    fn action_dim(&self) -> usize;
    /// Resets every environment, reseeding them from `seed`, so that what
    /// follows depends on `seed` alone (this is what makes a resumed run
    /// equal an uninterrupted one). Returns N x obs_dim observations.
    fn reset(&mut self, seed: u64) -> Result<Vec<f32>, EnvFailure>;
    /// Steps with N x action_dim actions in [-1, 1] (clipped by the env).
    fn step(&mut self, actions: &[f32]) -> Result<Transition, EnvFailure>;
}

/// A learner built for `n` environments of given sizes refuses any other.
pub fn check_sizes(
    env: &dyn VecEnvironment,
    learner: &str,
    n: usize,
    obs_dim: usize,
    action_dim: usize,
) -> super::R<()> {
    if (env.num_envs(), env.obs_dim(), env.action_dim()) != (n, obs_dim, action_dim) {
        return Err(super::RlError::Shape(format!(
            "environment is {} x (obs {}, action {}), {learner} was built for {n} x (obs {obs_dim}, action {action_dim})",
            env.num_envs(),
            env.obs_dim(),
            env.action_dim()
        )));
    }
    Ok(())
}
