//! Checkpoints: a directory with `weights.safetensors` (network weights and
//! optimiser moments) and `state.json` (normaliser, RNG states, counters,
//! config). Written to a temporary directory, then renamed into place, so a
//! kill never leaves a half-written checkpoint.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use candle_core::{Device, Tensor};

use super::{RlError, R};

pub const WEIGHTS: &str = "weights.safetensors";
pub const STATE: &str = "state.json";
/// The key of `state.json` that names the learner that wrote it.
pub const LEARNER_KEY: &str = "learner";

/// The key of `state.json` that marks a compact final policy: the actor's
/// weights only, no optimiser moments, critics or replay buffer. It acts;
/// it does not resume training.
pub const POLICY_ONLY_KEY: &str = "policy_only";

pub fn is_policy_only(state: &serde_json::Value) -> bool {
    state
        .get(POLICY_ONLY_KEY)
        .and_then(|v| v.as_bool())
        .unwrap_or(false)
}

/// Whether the checkpoint in `dir` is a compact final policy.
pub fn saved_policy_only(dir: &Path) -> R<bool> {
    Ok(is_policy_only(&read_state(dir)?))
}

fn read_state(dir: &Path) -> R<serde_json::Value> {
    let path = dir.join(STATE);
    let text = std::fs::read_to_string(&path).map_err(|e| RlError::checkpoint(&path, e))?;
    serde_json::from_str(&text).map_err(|e| RlError::checkpoint(&path, e))
}

/// The learner that wrote a checkpoint: the name in its `state.json`, or,
/// for checkpoints older than that key (before 2026-12-15), read from its
/// tensor names (SAC's are prefixed `q/`, PPO's `critic.`).
pub fn learner_of(dir: &Path) -> R<String> {
    if let Some(kind) = saved_learner(dir)? {
        return Ok(kind);
    }
    let (tensors, _) = load(dir)?;
    if tensors.keys().any(|k| k.starts_with("q/")) {
        Ok("sac".into())
    } else if tensors.keys().any(|k| k.starts_with("critic.")) {
        Ok("ppo".into())
    } else {
        Err(RlError::checkpoint(
            dir,
            "state.json names no learner and the tensors are neither PPO's nor SAC's",
        ))
    }
}

/// The learner a checkpoint was written by ("ppo", "sac"), `None` for
/// checkpoints older than the key.
pub fn saved_learner(dir: &Path) -> R<Option<String>> {
    Ok(read_state(dir)?
        .get(LEARNER_KEY)
        .and_then(|v| v.as_str())
        .map(String::from))
}

pub fn save(dir: &Path, tensors: &HashMap<String, Tensor>, state: &serde_json::Value) -> R<()> {
    let parent = dir
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(parent).map_err(|e| RlError::checkpoint(parent, e))?;
    let name = dir
        .file_name()
        .ok_or_else(|| RlError::checkpoint(dir, "not a directory name"))?;
    let tmp = parent.join(format!(
        ".{}.tmp{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).map_err(|e| RlError::checkpoint(&tmp, e))?;
    candle_core::safetensors::save(tensors, tmp.join(WEIGHTS))
        .map_err(|e| RlError::checkpoint(&tmp, e))?;
    let json = serde_json::to_vec_pretty(state).map_err(|e| RlError::checkpoint(dir, e))?;
    std::fs::write(tmp.join(STATE), json).map_err(|e| RlError::checkpoint(&tmp, e))?;
    for f in [WEIGHTS, STATE] {
        std::fs::File::open(tmp.join(f))
            .and_then(|f| f.sync_all())
            .map_err(|e| RlError::checkpoint(&tmp, e))?;
    }
    let old: PathBuf = parent.join(format!(
        ".{}.old{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    if dir.exists() {
        std::fs::rename(dir, &old).map_err(|e| RlError::checkpoint(dir, e))?;
    }
    std::fs::rename(&tmp, dir).map_err(|e| RlError::checkpoint(dir, e))?;
    let _ = std::fs::remove_dir_all(&old);
    Ok(())
}

pub fn load(dir: &Path) -> R<(HashMap<String, Tensor>, serde_json::Value)> {
    let weights = dir.join(WEIGHTS);
    let tensors = candle_core::safetensors::load(&weights, &Device::Cpu)
        .map_err(|e| RlError::checkpoint(&weights, e))?;
    let state_path = dir.join(STATE);
    let text =
        std::fs::read_to_string(&state_path).map_err(|e| RlError::checkpoint(&state_path, e))?;
    let state = serde_json::from_str(&text).map_err(|e| RlError::checkpoint(&state_path, e))?;
    Ok((tensors, state))
}

/// The typed learner state of `state.json`; errors name the checkpoint.
pub fn parse_state<T: serde::de::DeserializeOwned>(dir: &Path, json: &serde_json::Value) -> R<T> {
    serde_json::from_value(json.clone())
        .map_err(|err| RlError::checkpoint(dir, format!("state.json: {err}")))
}

/// A checkpoint is only resumed with the environment count it was made with.
pub fn check_num_envs(dir: &Path, saved: usize, wanted: usize) -> R<()> {
    if saved != wanted {
        return Err(RlError::checkpoint(
            dir,
            format!("made with {saved} environments, not {wanted}"),
        ));
    }
    Ok(())
}
