//! What a PPO checkpoint holds: the weights and Adam's moments as
//! safetensors, everything else as `state.json`; and the compact final
//! policy (the actor alone).

use std::path::Path;

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::{Ppo, PpoConfig};
use crate::rl::checkpoint;
use crate::rl::normalizer::RunningStats;
use crate::rl::storage::Rollout;
use crate::rl::R;

/// The parameters a compact final policy keeps (`Ppo::save_policy`).
fn is_actor(name: &str) -> bool {
    name.starts_with("actor.")
}

/// What a PPO run changes as it trains besides its weights and Adam's
/// moments. It is saved and restored whole: a counter added here is
/// checkpointed with no other change.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Progress {
    /// Environment steps collected (over every environment).
    pub global_step: u64,
    /// Updates done.
    pub iteration: u64,
    /// PPO's own stream: initialisation, then the policy's noise.
    pub rng: ChaCha8Rng,
    pub obs_stats: RunningStats,
    pub return_stats: RunningStats,
    /// Each environment's discounted return so far (reward scaling).
    pub discounted_returns: Vec<f64>,
    /// Transitions collected outside the rollout (eeppo_reuse's ES winner),
    /// waiting for the next update.
    #[serde(default)]
    pub pending: Option<Rollout>,
}

/// What a checkpoint records of the run's make: enough to rebuild the
/// networks and the optimiser before [`Progress`] and the weights go back.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Make {
    config: PpoConfig,
    obs_dim: usize,
    action_dim: usize,
    num_envs: usize,
    adam_step: u64,
    /// The config's `total_steps` (not part of the config's serialised
    /// form); absent in checkpoints that kept it inside the config.
    #[serde(default)]
    total_steps: Option<u64>,
}

impl Ppo {
    /// `state.json`: the make and the progress side by side in one object
    /// (the layout of every PPO checkpoint so far), the caller's `extra`.
    fn state(&self, dir: &Path, extra: serde_json::Value) -> R<serde_json::Value> {
        let make = Make {
            config: self.config.clone(),
            obs_dim: self.obs_dim,
            action_dim: self.action_dim,
            num_envs: self.num_envs,
            adam_step: self.opt.step,
            total_steps: Some(self.config.total_steps),
        };
        let mut state = checkpoint::state_of(dir, &make, &self.progress)?;
        state["extra"] = extra;
        state[checkpoint::LEARNER_KEY] = "ppo".into();
        Ok(state)
    }

    /// Saves weights, optimiser moments and state (atomically). Call at an
    /// iteration boundary; the run continues after `begin` with the boundary
    /// seed, in the saved run and in the resumed one alike.
    pub fn save(&self, dir: &Path, extra: serde_json::Value) -> R<()> {
        let mut tensors = self.params.tensors(&self.params.data, "", "");
        tensors.extend(self.opt.state_tensors(&self.params, "adam"));
        checkpoint::save(dir, &tensors, &self.state(dir, extra)?)
    }

    /// Saves what acting needs: the actor (and its log-std) and the
    /// observation normaliser; no critic, no optimiser moments.
    pub fn save_policy(&self, dir: &Path, extra: serde_json::Value) -> R<()> {
        let tensors = self
            .params
            .tensors_where(&self.params.data, "", "", &is_actor);
        let mut state = self.state(dir, extra)?;
        state[checkpoint::POLICY_ONLY_KEY] = true.into();
        checkpoint::save(dir, &tensors, &state)
    }

    /// Rebuilds a PPO from a checkpoint; `config` must match the saved one
    /// in every network size. Returns the `extra` value saved with it.
    pub fn load(dir: &Path, num_envs: usize) -> R<(Self, serde_json::Value)> {
        let (tensors, state_json) = checkpoint::load(dir)?;
        let state: Make = checkpoint::parse_state(dir, &state_json)?;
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
        ppo.progress = checkpoint::parse_state(dir, &state_json)?;
        Ok((
            ppo,
            state_json
                .get("extra")
                .cloned()
                .unwrap_or(serde_json::Value::Null),
        ))
    }
}
