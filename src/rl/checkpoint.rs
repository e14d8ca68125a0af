//! Checkpoints: a directory with `weights.safetensors` (network weights and
//! optimiser moments) and `state.json` (normaliser, RNG states, counters,
//! config). Written to a temporary directory, then renamed into place, so a
//! kill never leaves a half-written checkpoint.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use candle_core::{Device, Tensor};

pub const WEIGHTS: &str = "weights.safetensors";
pub const STATE: &str = "state.json";
/// The key of `state.json` that names the learner that wrote it.
pub const LEARNER_KEY: &str = "learner";

/// The learner a checkpoint was written by ("ppo", "sac"), `None` for
/// checkpoints older than the key.
pub fn saved_learner(dir: &Path) -> Result<Option<String>, String> {
    let path = dir.join(STATE);
    let text = std::fs::read_to_string(&path)
        .map_err(|e| format!("checkpoint {}: {e}", path.display()))?;
    let state: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| format!("checkpoint {}: {e}", path.display()))?;
    Ok(state
        .get(LEARNER_KEY)
        .and_then(|v| v.as_str())
        .map(String::from))
}

pub fn save(
    dir: &Path,
    tensors: &HashMap<String, Tensor>,
    state: &serde_json::Value,
) -> Result<(), String> {
    let parent = dir
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(parent).map_err(|e| format!("{}: {e}", parent.display()))?;
    let name = dir
        .file_name()
        .ok_or_else(|| format!("{}: not a directory name", dir.display()))?;
    let tmp = parent.join(format!(
        ".{}.tmp{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).map_err(|e| format!("{}: {e}", tmp.display()))?;
    candle_core::safetensors::save(tensors, tmp.join(WEIGHTS))
        .map_err(|e| format!("{}: {e}", tmp.display()))?;
    let json = serde_json::to_vec_pretty(state).map_err(|e| e.to_string())?;
    std::fs::write(tmp.join(STATE), json).map_err(|e| format!("{}: {e}", tmp.display()))?;
    for f in [WEIGHTS, STATE] {
        std::fs::File::open(tmp.join(f))
            .and_then(|f| f.sync_all())
            .map_err(|e| e.to_string())?;
    }
    let old: PathBuf = parent.join(format!(
        ".{}.old{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    if dir.exists() {
        std::fs::rename(dir, &old).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    std::fs::rename(&tmp, dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let _ = std::fs::remove_dir_all(&old);
    Ok(())
}

pub fn load(dir: &Path) -> Result<(HashMap<String, Tensor>, serde_json::Value), String> {
    let weights = dir.join(WEIGHTS);
    let tensors = candle_core::safetensors::load(&weights, &Device::Cpu)
        .map_err(|e| format!("checkpoint {}: {e}", weights.display()))?;
    let state_path = dir.join(STATE);
    let text = std::fs::read_to_string(&state_path)
        .map_err(|e| format!("checkpoint {}: {e}", state_path.display()))?;
    let state = serde_json::from_str(&text)
        .map_err(|e| format!("checkpoint {}: {e}", state_path.display()))?;
    Ok((tensors, state))
}

/// The typed learner state of `state.json`; errors name the checkpoint.
pub fn parse_state<T: serde::de::DeserializeOwned>(
    dir: &Path,
    json: &serde_json::Value,
) -> Result<T, String> {
    serde_json::from_value(json.clone())
        .map_err(|err| format!("checkpoint {}: state.json: {err}", dir.display()))
}

/// A checkpoint is only resumed with the environment count it was made with.
pub fn check_num_envs(dir: &Path, saved: usize, wanted: usize) -> Result<(), String> {
    if saved != wanted {
        return Err(format!(
            "checkpoint {} was made with {saved} environments, not {wanted}",
            dir.display()
        ));
    }
    Ok(())
}
