//! What a SAC checkpoint holds: the networks, targets, temperature and
//! Adam's moments as safetensors, the replay buffer as a raw file
//! (`replay.f32`), everything else as `state.json`; and the compact final
//! policy (the actor alone).

use std::path::Path;

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::{Sac, SacConfig};
use crate::rl::checkpoint;
use crate::rl::tensors::Tensors;
use crate::rl::{RlError, R};

/// The name of the replay buffer's raw file in a checkpoint (`replay.f32`).
const REPLAY: &str = "replay";

/// What a SAC run changes as it trains besides its weights, Adam's
/// moments and the replay buffer. It is saved and restored whole: a
/// counter added here is checkpointed with no other change.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Progress {
    /// Environment steps collected (over every environment).
    pub global_step: u64,
    /// Updates done.
    pub updates: u64,
    /// Updates owed but not yet run (`updates_per_step` below 1).
    pub update_debt: f64,
    /// SAC's own stream: initialisation, warm-up actions, the policy's
    /// noise and the minibatches.
    pub rng: ChaCha8Rng,
}

/// What a checkpoint records besides [`Progress`]: the run's make (enough
/// to rebuild the networks), and where the optimisers and the replay
/// buffer's ring stand (their data are the weights file and `replay.f32`).
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Make {
    config: SacConfig,
    obs_dim: usize,
    action_dim: usize,
    num_envs: usize,
    adam_steps: [u64; 3],
    buffer_len: usize,
    buffer_next: usize,
}

impl Sac {
    /// `state.json`: the make and the progress side by side in one object
    /// (the layout of every SAC checkpoint so far), the caller's `extra`;
    /// `with_buffer` false records an empty buffer (a final policy).
    fn state(&self, dir: &Path, extra: serde_json::Value, with_buffer: bool) -> R<serde_json::Value> {
        let (buffer_len, buffer_next) = if with_buffer {
            (self.buffer.len, self.buffer.next)
        } else {
            (0, 0)
        };
        let make = Make {
            config: self.config.clone(),
            obs_dim: self.obs_dim,
            action_dim: self.action_dim,
            num_envs: self.num_envs,
            adam_steps: [self.actor_opt.step, self.q_opt.step, self.alpha_opt.step],
            buffer_len,
            buffer_next,
        };
        let mut state = checkpoint::state_of(dir, &make, &self.progress)?;
        state["extra"] = extra;
        state[checkpoint::LEARNER_KEY] = "sac".into();
        Ok(state)
    }

    pub fn save(&self, dir: &Path, extra: serde_json::Value) -> R<()> {
        let mut tensors = Tensors::new();
        for (prefix, p) in [
            ("actor/", &self.actor_params),
            ("q/", &self.q_params),
            ("alpha/", &self.alpha_params),
        ] {
            tensors.extend(p.tensors(&p.data, prefix, ""));
        }
        // The targets share the critics' layout.
        tensors.extend(
            self.q_params
                .tensors(&self.target_params.data, "target/", ""),
        );
        tensors.extend(
            self.actor_opt
                .state_tensors(&self.actor_params, "adam_actor"),
        );
        tensors.extend(self.q_opt.state_tensors(&self.q_params, "adam_q"));
        tensors.extend(
            self.alpha_opt
                .state_tensors(&self.alpha_params, "adam_alpha"),
        );
        let json = self.state(dir, extra, true)?;
        // The replay buffer is streamed from its own memory: no copy.
        let replay = [checkpoint::RawArray {
            name: REPLAY,
            data: &self.buffer.data,
        }];
        let raw: &[checkpoint::RawArray] = if self.buffer.len > 0 { &replay } else { &[] };
        checkpoint::save_with(dir, &tensors, &json, raw)
    }

    /// Saves what acting needs: the actor's weights (a 0.4 M-step SAC's
    /// checkpoint is mostly its replay buffer, ~170 MB; this is ~0.3 MB).
    pub fn save_policy(&self, dir: &Path, extra: serde_json::Value) -> R<()> {
        let tensors = self
            .actor_params
            .tensors(&self.actor_params.data, "actor/", "");
        let mut json = self.state(dir, extra, false)?;
        json[checkpoint::POLICY_ONLY_KEY] = true.into();
        checkpoint::save(dir, &tensors, &json)
    }

    pub fn load(dir: &Path, num_envs: usize) -> R<(Self, serde_json::Value)> {
        let (tensors, json) = checkpoint::load(dir)?;
        let s: Make = checkpoint::parse_state(dir, &json)?;
        checkpoint::check_num_envs(dir, s.num_envs, num_envs)?;
        let mut sac = Sac::new(s.config.clone(), s.obs_dim, s.action_dim, num_envs, 0)?;
        sac.policy_only = checkpoint::is_policy_only(&json);
        sac.progress = checkpoint::parse_state(dir, &json)?;
        if sac.policy_only {
            let mut data = std::mem::take(&mut sac.actor_params.data);
            sac.actor_params
                .restore(&mut data, &tensors, "actor/", "", dir)?;
            sac.actor_params.data = data;
            let extra = json.get("extra").cloned();
            return Ok((sac, extra.unwrap_or(serde_json::Value::Null)));
        }
        for (prefix, which) in [("actor/", 0), ("q/", 1), ("target/", 2), ("alpha/", 3)] {
            let set = match which {
                0 => &mut sac.actor_params,
                1 => &mut sac.q_params,
                2 => &mut sac.target_params,
                _ => &mut sac.alpha_params,
            };
            let mut data = std::mem::take(&mut set.data);
            set.restore(&mut data, &tensors, prefix, "", dir)?;
            set.data = data;
        }
        sac.actor_opt.load_state(
            &sac.actor_params,
            "adam_actor",
            &tensors,
            s.adam_steps[0],
            dir,
        )?;
        sac.q_opt
            .load_state(&sac.q_params, "adam_q", &tensors, s.adam_steps[1], dir)?;
        sac.alpha_opt.load_state(
            &sac.alpha_params,
            "adam_alpha",
            &tensors,
            s.adam_steps[2],
            dir,
        )?;
        if s.buffer_len > 0 {
            sac.buffer.data = match checkpoint::load_raw(dir, REPLAY)? {
                Some(rows) => rows,
                // Checkpoints before 2026-12-16 kept it as a tensor.
                None => tensors
                    .get("replay")
                    .ok_or_else(|| RlError::checkpoint(dir, "missing the replay buffer"))?
                    .data
                    .clone(),
            };
            let w = sac.buffer.row_width();
            if sac.buffer.data.len() % w != 0 || sac.buffer.data.len() / w < s.buffer_len {
                return Err(RlError::checkpoint(
                    dir,
                    format!(
                        "replay buffer of {} values is not {} rows of {w}",
                        sac.buffer.data.len(),
                        s.buffer_len
                    ),
                ));
            }
        }
        sac.buffer.len = s.buffer_len;
        sac.buffer.next = s.buffer_next;
        Ok((
            sac,
            json.get("extra")
                .cloned()
                .unwrap_or(serde_json::Value::Null),
        ))
    }
}
