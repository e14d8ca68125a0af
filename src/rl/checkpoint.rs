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

/// The learner a checkpoint was written by ("ppo", "sac"), `None` for
/// checkpoints older than the key.
pub fn saved_learner(dir: &Path) -> R<Option<String>> {
    let path = dir.join(STATE);
    let text = std::fs::read_to_string(&path).map_err(|e| RlError::checkpoint(&path, e))?;
    let state: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| RlError::checkpoint(&path, e))?;
    Ok(state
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
