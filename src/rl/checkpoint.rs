//! Checkpoints: a directory with `weights.safetensors` (network weights and
//! optimiser moments) and `state.json` (normaliser, RNG states, counters,
//! config). Written to a temporary directory, then renamed into place, so a
//! kill never leaves a half-written checkpoint.

use std::path::{Path, PathBuf};

use super::tensors::{self, Tensors};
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

/// The file that lists every other file of a checkpoint with its length
/// and FNV-1a 64 checksum; written last, so a checkpoint with a manifest
/// is complete. Checkpoints without one (before 2026-12-16) do not load,
/// except in `gaitlab rescore`, which seals them ([`seal`]).
pub const MANIFEST: &str = "manifest.json";

/// FNV-1a, 64 bits, over bytes: cheap, streamable, and enough to catch
/// flipped bytes (not an adversary).
#[derive(Debug, Clone, Copy)]
pub struct Fnv1a64(u64);

impl Default for Fnv1a64 {
    fn default() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv1a64 {
    pub fn update(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3);
        }
    }

    pub fn hex(&self) -> String {
        format!("{:016x}", self.0)
    }
}

/// Length and checksum of a file, read in chunks.
fn digest_file(path: &Path) -> R<(u64, String)> {
    use std::io::Read;
    let mut f = std::fs::File::open(path).map_err(|e| RlError::checkpoint(path, e))?;
    let mut hash = Fnv1a64::default();
    let mut buf = vec![0u8; 1 << 16];
    let mut len = 0u64;
    loop {
        let n = f.read(&mut buf).map_err(|e| RlError::checkpoint(path, e))?;
        if n == 0 {
            break;
        }
        hash.update(&buf[..n]);
        len += n as u64;
    }
    Ok((len, hash.hex()))
}

/// An f32 array stored beside the tensors as raw little-endian bytes
/// (SAC's replay buffer): streamed to disk from the learner's own memory,
/// without the copy a safetensors tensor would need.
pub struct RawArray<'a> {
    pub name: &'a str,
    pub data: &'a [f32],
}

/// Writes `data` to `path` in chunks, returning its length and checksum.
fn write_raw(path: &Path, data: &[f32]) -> R<(u64, String)> {
    use std::io::Write;
    let f = std::fs::File::create(path).map_err(|e| RlError::checkpoint(path, e))?;
    let mut w = std::io::BufWriter::with_capacity(1 << 16, f);
    let mut hash = Fnv1a64::default();
    let mut chunk = Vec::with_capacity(4 * 4096);
    for block in data.chunks(4096) {
        chunk.clear();
        for v in block {
            chunk.extend_from_slice(&v.to_le_bytes());
        }
        hash.update(&chunk);
        w.write_all(&chunk)
            .map_err(|e| RlError::checkpoint(path, e))?;
    }
    let f = w
        .into_inner()
        .map_err(|e| RlError::checkpoint(path, e.error()))?;
    f.sync_all().map_err(|e| RlError::checkpoint(path, e))?;
    Ok((4 * data.len() as u64, hash.hex()))
}

fn sync_dir(dir: &Path) {
    // Makes the renames durable; not every file system allows it.
    if let Ok(f) = std::fs::File::open(dir) {
        let _ = f.sync_all();
    }
}

/// The leftovers of [`save_with`] beside `dir`: its unfinished or complete
/// temporaries (`.NAME.tmpPID_N`, `is_old` false) and previous checkpoints
/// moved aside (`.NAME.oldPID_N`, `is_old` true), sorted.
fn temporary_dirs(dir: &Path) -> R<Vec<(PathBuf, bool)>> {
    let parent = crate::io::parent_of(dir);
    let name = dir
        .file_name()
        .ok_or_else(|| RlError::checkpoint(dir, "not a directory name"))?
        .to_string_lossy()
        .to_string();
    let mut found = Vec::new();
    let entries = match std::fs::read_dir(parent) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(found),
        Err(e) => return Err(RlError::checkpoint(parent, e)),
    };
    for entry in entries.flatten() {
        let file = entry.file_name().to_string_lossy().to_string();
        if let Some(rest) = file.strip_prefix(&format!(".{name}.")) {
            for tag in ["tmp", "old"] {
                if rest.strip_prefix(tag).is_some_and(crate::io::is_writer_tag) {
                    found.push((entry.path(), tag == "old"));
                }
            }
        }
    }
    found.sort();
    Ok(found)
}

pub fn save(dir: &Path, tensors: &Tensors, state: &serde_json::Value) -> R<()> {
    save_with(dir, tensors, state, &[])
}

/// Writes a checkpoint: tensors, `state`, raw arrays and the manifest into
/// a temporary directory, then replaces `dir` in two renames (`dir` to
/// `.NAME.oldPID_N`, the temporary to `dir`). A crash between the two leaves
/// no `dir` but a complete temporary, which [`recover`] puts in place.
pub fn save_with(
    dir: &Path,
    tensors: &Tensors,
    state: &serde_json::Value,
    raw: &[RawArray],
) -> R<()> {
    let parent = crate::io::parent_of(dir);
    std::fs::create_dir_all(parent).map_err(|e| RlError::checkpoint(parent, e))?;
    let name = dir
        .file_name()
        .ok_or_else(|| RlError::checkpoint(dir, "not a directory name"))?;
    let tmp = crate::io::temporary_for(dir).map_err(|e| RlError::checkpoint(dir, e))?;
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).map_err(|e| RlError::checkpoint(&tmp, e))?;
    let mut files = serde_json::Map::new();
    let mut record = |file: &str, (bytes, hash): (u64, String)| {
        files.insert(
            file.to_string(),
            serde_json::json!({"bytes": bytes, "fnv1a64": hash}),
        );
    };
    let weights = tmp.join(WEIGHTS);
    tensors::save(tensors, &weights).map_err(|e| RlError::checkpoint(&weights, e))?;
    std::fs::File::open(&weights)
        .and_then(|f| f.sync_all())
        .map_err(|e| RlError::checkpoint(&weights, e))?;
    record(WEIGHTS, digest_file(&weights)?);
    let json = serde_json::to_vec_pretty(state).map_err(|e| RlError::checkpoint(dir, e))?;
    let state_path = tmp.join(STATE);
    crate::io::write_atomic(&state_path, &json).map_err(|e| RlError::checkpoint(&state_path, e))?;
    let mut hash = Fnv1a64::default();
    hash.update(&json);
    record(STATE, (json.len() as u64, hash.hex()));
    for array in raw {
        let file = format!("{}.f32", array.name);
        record(&file, write_raw(&tmp.join(&file), array.data)?);
    }
    write_manifest(&tmp, files)?;
    sync_dir(&tmp);
    let old: PathBuf = parent.join(format!(
        ".{}.old{}",
        name.to_string_lossy(),
        crate::io::writer_tag()
    ));
    if dir.exists() {
        std::fs::rename(dir, &old).map_err(|e| RlError::checkpoint(dir, e))?;
    }
    std::fs::rename(&tmp, dir).map_err(|e| RlError::checkpoint(dir, e))?;
    sync_dir(parent);
    let _ = std::fs::remove_dir_all(&old);
    Ok(())
}

/// Checks every file the manifest of `dir` lists against its length and
/// checksum; `Ok(false)` if there is no manifest (a checkpoint written
/// before 2026-12-16). A manifest must list the weights and the state.
pub fn verify(dir: &Path) -> R<bool> {
    let path = dir.join(MANIFEST);
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(false),
        Err(e) => return Err(RlError::checkpoint(&path, e)),
    };
    let manifest: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| RlError::checkpoint(&path, e))?;
    let files = manifest
        .get("files")
        .and_then(|f| f.as_object())
        .ok_or_else(|| RlError::checkpoint(&path, "no 'files' table"))?;
    for required in [WEIGHTS, STATE] {
        if !files.contains_key(required) {
            return Err(RlError::checkpoint(
                &path,
                format!("lists no {required}; the checkpoint cannot be trusted (delete it, or rerun with --restart)"),
            ));
        }
    }
    for (file, want) in files {
        if file.contains('/') || file.starts_with('.') {
            return Err(RlError::checkpoint(
                &path,
                format!("names a file outside the checkpoint: {file:?}"),
            ));
        }
        let (bytes, hash) = digest_file(&dir.join(file))?;
        let want_bytes = want.get("bytes").and_then(|b| b.as_u64());
        let want_hash = want.get("fnv1a64").and_then(|h| h.as_str());
        if want_bytes != Some(bytes) || want_hash != Some(hash.as_str()) {
            return Err(RlError::checkpoint(
                &dir.join(file),
                format!(
                    "corrupt: {bytes} bytes with checksum {hash}, but the manifest says {} bytes, {}; the checkpoint cannot be trusted (delete it, or rerun with --restart)",
                    want_bytes.map_or("?".into(), |b| b.to_string()),
                    want_hash.unwrap_or("?")
                ),
            ));
        }
    }
    // Every data file is listed: an unlisted one would load unchecked.
    for entry in std::fs::read_dir(dir).map_err(|e| RlError::checkpoint(dir, e))? {
        let name = entry.map_err(|e| RlError::checkpoint(dir, e))?.file_name();
        let name = name.to_string_lossy();
        if name != MANIFEST && !files.contains_key(name.as_ref()) {
            return Err(RlError::checkpoint(
                &dir.join(name.as_ref()),
                "is not in the checkpoint's manifest; the checkpoint cannot be trusted (delete it, or rerun with --restart)",
            ));
        }
    }
    Ok(true)
}

thread_local! {
    static UNSEALED_ALLOWED: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Runs `f` with checkpoints without a manifest loadable on this thread:
/// only `gaitlab rescore`, which seals a final policy (writes its manifest)
/// after its re-evaluation reproduces the job's records.
pub fn allowing_unsealed<T>(f: impl FnOnce() -> T) -> T {
    UNSEALED_ALLOWED.with(|a| a.set(true));
    let out = f();
    UNSEALED_ALLOWED.with(|a| a.set(false));
    out
}

/// Verifies `dir` and refuses one without a manifest (outside
/// [`allowing_unsealed`]).
fn verify_sealed(dir: &Path) -> R<()> {
    if verify(dir)? || UNSEALED_ALLOWED.with(|a| a.get()) {
        return Ok(());
    }
    Err(RlError::checkpoint(
        dir,
        format!(
            "no {MANIFEST}, so nothing can show that its weights and state are the ones \
             written; a final policy from before manifests (2026-12-16) is sealed by \
             `gaitlab rescore RUN_DIR` once it reproduces its job's records; a training \
             checkpoint: rerun the job with --restart"
        ),
    ))
}

/// Writes the manifest of a checkpoint that has none, over the files it
/// has (the caller has shown they are right: [`allowing_unsealed`]).
pub fn seal(dir: &Path) -> R<()> {
    if dir.join(MANIFEST).exists() {
        return Err(RlError::checkpoint(dir, "already has a manifest"));
    }
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map_err(|e| RlError::checkpoint(dir, e))?
        .map(|e| e.map(|e| e.file_name().to_string_lossy().into_owned()))
        .collect::<Result<_, _>>()
        .map_err(|e| RlError::checkpoint(dir, e))?;
    names.sort();
    let mut files = serde_json::Map::new();
    for name in names {
        let (bytes, hash) = digest_file(&dir.join(&name))?;
        files.insert(name, serde_json::json!({"bytes": bytes, "fnv1a64": hash}));
    }
    write_manifest(dir, files)?;
    verify(dir).map(|_| ())
}

fn write_manifest(dir: &Path, files: serde_json::Map<String, serde_json::Value>) -> R<()> {
    let manifest = serde_json::json!({"format": 1, "files": files});
    let manifest_path = dir.join(MANIFEST);
    crate::io::write_atomic(
        &manifest_path,
        &serde_json::to_vec_pretty(&manifest).map_err(|e| RlError::checkpoint(dir, e))?,
    )
    .map_err(|e| RlError::checkpoint(&manifest_path, e))
}

/// After a crash inside [`save_with`]'s two renames: if `dir` is missing
/// but a complete temporary (its manifest verifies) or the previous
/// checkpoint (`.NAME.old*`) is there, puts the newest good one in place.
/// Then removes the leftover temporaries. Returns what was restored. The
/// caller must own the directory (hold the job's lock).
pub fn recover(dir: &Path) -> R<Option<PathBuf>> {
    let leftovers = temporary_dirs(dir)?;
    let mut restored = None;
    if !dir.exists() {
        // Temporaries first: a complete one is newer than what was moved aside.
        let newest_first = leftovers
            .iter()
            .filter(|(_, old)| !old)
            .chain(leftovers.iter().filter(|(_, old)| *old));
        for (candidate, is_old) in newest_first {
            let good = match verify(candidate) {
                Ok(true) => true,
                // A temporary without a manifest is unfinished; an old
                // checkpoint may predate manifests.
                Ok(false) => {
                    *is_old && candidate.join(STATE).exists() && candidate.join(WEIGHTS).exists()
                }
                Err(_) => false,
            };
            if good {
                std::fs::rename(candidate, dir).map_err(|e| RlError::checkpoint(dir, e))?;
                restored = Some(candidate.clone());
                break;
            }
        }
    }
    for (p, _) in leftovers {
        if Some(&p) != restored.as_ref() {
            std::fs::remove_dir_all(&p).map_err(|e| RlError::checkpoint(&p, e))?;
        }
    }
    Ok(restored)
}

pub fn load(dir: &Path) -> R<(Tensors, serde_json::Value)> {
    verify_sealed(dir)?;
    let weights = dir.join(WEIGHTS);
    let tensors = tensors::load(&weights).map_err(|e| RlError::checkpoint(&weights, e))?;
    let state_path = dir.join(STATE);
    let text =
        std::fs::read_to_string(&state_path).map_err(|e| RlError::checkpoint(&state_path, e))?;
    let state = serde_json::from_str(&text).map_err(|e| RlError::checkpoint(&state_path, e))?;
    Ok((tensors, state))
}

/// Reads a raw array written by [`save_with`] (`None` if the checkpoint has
/// none of that name); [`load`] has verified its checksum.
pub fn load_raw(dir: &Path, name: &str) -> R<Option<Vec<f32>>> {
    use std::io::Read;
    let path = dir.join(format!("{name}.f32"));
    let mut f = match std::fs::File::open(&path) {
        Ok(f) => f,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(RlError::checkpoint(&path, e)),
    };
    let len = f
        .metadata()
        .map_err(|e| RlError::checkpoint(&path, e))?
        .len();
    if len % 4 != 0 {
        return Err(RlError::checkpoint(
            &path,
            format!("{len} bytes is not a whole number of f32"),
        ));
    }
    // Whole chunks of the known length: no value straddles two reads.
    let mut out = Vec::with_capacity((len / 4) as usize);
    let mut buf = vec![0u8; 1 << 16];
    let mut left = len as usize;
    while left > 0 {
        let chunk = &mut buf[..left.min(1 << 16)];
        f.read_exact(chunk)
            .map_err(|e| RlError::checkpoint(&path, e))?;
        out.extend(
            chunk
                .chunks_exact(4)
                .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])),
        );
        left -= chunk.len();
    }
    Ok(Some(out))
}

/// A learner's `state.json` object from two parts (each serialising to an
/// object): their keys side by side, so that each part reads itself back
/// from the whole with [`parse_state`].
pub fn state_of<A: serde::Serialize, B: serde::Serialize>(
    dir: &Path,
    a: &A,
    b: &B,
) -> R<serde_json::Value> {
    let mut whole = json_object(dir, a)?;
    for (k, v) in json_object(dir, b)? {
        if whole.insert(k.clone(), v).is_some() {
            return Err(RlError::checkpoint(
                dir,
                format!("two parts of state.json both hold '{k}'"),
            ));
        }
    }
    Ok(serde_json::Value::Object(whole))
}

fn json_object<T: serde::Serialize>(
    dir: &Path,
    part: &T,
) -> R<serde_json::Map<String, serde_json::Value>> {
    match serde_json::to_value(part).map_err(|err| RlError::checkpoint(dir, err))? {
        serde_json::Value::Object(m) => Ok(m),
        other => Err(RlError::checkpoint(
            dir,
            format!("a part of state.json is not an object: {other}"),
        )),
    }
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
