//! What keeps a job's directory honest: one process at a time (a lock that
//! names its holder), and the job's effective configuration written when
//! it starts, so that a job never resumes, or reports as finished, under a
//! config other than the one it ran with.

use super::error::{ExperimentError, Result};
use std::io::Write as _;
use std::path::{Path, PathBuf};

use super::config::ExperimentConfig;
use super::job_dir::Job;

pub use super::job_dir::JOB_CONFIG;
const LOCK: &str = ".lock";

/// A held lock on a job directory; released when dropped (or when the
/// process dies: the operating system releases it).
pub struct JobLock {
    _file: std::fs::File,
}

/// Takes the job directory's lock, or names the process that holds it.
pub fn lock(dir: &Path) -> Result<JobLock> {
    std::fs::create_dir_all(dir).map_err(|e| ExperimentError::at(dir, e))?;
    let path = dir.join(LOCK);
    let mut file = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&path)
        .map_err(|e| ExperimentError::at(&path, e))?;
    match file.try_lock() {
        Ok(()) => {}
        Err(std::fs::TryLockError::WouldBlock) => {
            let holder = std::fs::read_to_string(&path).unwrap_or_default();
            return Err(ExperimentError::Held {
                dir: dir.to_path_buf(),
                holder: crate::check::shorten(holder.trim(), 200),
            });
        }
        Err(std::fs::TryLockError::Error(e)) => {
            return Err(ExperimentError::Invalid(format!(
                "{}: cannot lock: {e}",
                path.display()
            )))
        }
    }
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname").unwrap_or_default();
    file.set_len(0)
        .and_then(|_| write!(file, "pid {} on {}", std::process::id(), host.trim()))
        .map_err(|e| ExperimentError::at(&path, e))?;
    Ok(JobLock { _file: file })
}

/// Takes the job directory's lock, waiting while another process holds
/// it; `waiting` hears, once, who holds it.
pub fn lock_waiting(dir: &Path, waiting: &dyn Fn(&str)) -> Result<JobLock> {
    let mut told = false;
    loop {
        match lock(dir) {
            Err(ExperimentError::Held { holder, .. }) => {
                if !told {
                    waiting(&holder);
                    told = true;
                }
                std::thread::sleep(std::time::Duration::from_millis(500));
            }
            other => return other,
        }
    }
}

/// The settings that decide a job's numbers: the experiment file without
/// what only chooses which jobs run where (name, results, archive, the
/// algorithm and seed lists, parallelism), with the job's own algorithm,
/// seed and budget.
pub fn effective_config(cfg: &ExperimentConfig, job: Job) -> Result<serde_json::Value> {
    let mut value = serde_json::to_value(cfg).map_err(ExperimentError::internal)?;
    let map = value
        .as_object_mut()
        .ok_or_else(|| ExperimentError::Invalid("experiment config is not a mapping".into()))?;
    for key in [
        "name",
        "results",
        "archive",
        "algorithms",
        "seeds",
        "budgets",
        "parallel_jobs",
        "threads_per_job",
    ] {
        map.remove(key);
    }
    // Inside an experiment the ES scores on the job's threads.
    if let Some(es) = map.get_mut("es").and_then(|e| e.as_object_mut()) {
        es.remove("threads");
    }
    map.insert(ROBOT_FILES.into(), robot_files(&cfg.env.sim)?);
    map.insert("algorithm".into(), job.algorithm.name().into());
    map.insert("seed".into(), job.seed.into());
    map.insert(
        "total_steps".into(),
        cfg.total_steps_for(job.algorithm).into(),
    );
    Ok(value)
}

/// The key of a job's effective config that holds its robot files'
/// checksums (jobs started before 2026-12-18 have none).
pub const ROBOT_FILES: &str = "robot_files";

/// The robot spec and URDF a setup loads, each with its path and FNV-1a 64
/// checksum: an edited link mass or gain is a changed setting like any
/// other. Bundled copies (gaitlab run from another directory) hash as the
/// files they are copies of.
pub fn robot_files(sim: &crate::robot::SimSetup) -> Result<serde_json::Value> {
    let digest = |path: &Path, bundled: &[(&str, &str)]| -> Result<serde_json::Value> {
        let text = crate::io::read_or_bundled(path, bundled, crate::io::MAX_URDF_BYTES)
            .map_err(|e| ExperimentError::at(path, e))?;
        let mut hash = crate::rl::checkpoint::Fnv1a64::default();
        hash.update(text.as_bytes());
        Ok(serde_json::json!({"path": path.display().to_string(), "fnv1a64": hash.hex()}))
    };
    Ok(serde_json::json!({
        "robot": digest(&sim.robot, &crate::robot::spec::BUNDLED_SPECS)?,
        "urdf": digest(&sim.urdf, &crate::sim::urdf::BUNDLED_URDFS)?,
    }))
}

/// Reads a job directory's stored effective config (`None`: the job has
/// none, as jobs before 2026-12-16 have not).
pub fn stored_config(dir: &Path) -> Result<Option<serde_json::Value>> {
    let path = dir.join(JOB_CONFIG);
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(ExperimentError::at(&path, e)),
    };
    serde_json::from_str(&text)
        .map(Some)
        .map_err(|e| ExperimentError::at(&path, e))
}

/// One setting of a job's stored config, by JSON pointer
/// (`/es_schedule/apply`); None when the job has no config or the config
/// leaves the setting at its default (defaults are not stored).
pub fn stored_setting(dir: &Path, pointer: &str) -> Result<Option<serde_json::Value>> {
    Ok(stored_config(dir)?.and_then(|c| c.pointer(pointer).cloned()))
}

/// The changes between a job's stored config and `now` that can change
/// its numbers (robot checksums only where the job recorded them).
pub fn relevant_changes(
    stored: &serde_json::Value,
    now: &serde_json::Value,
    job: Job,
) -> Vec<String> {
    let has_robot_files = stored.get(ROBOT_FILES).is_some();
    changed_keys(stored, now)
        .into_iter()
        .filter(|change| has_robot_files || !change.starts_with(ROBOT_FILES))
        .filter(|change| decides_numbers_of(change, job))
        .collect()
}

/// Flattens JSON to dotted paths and leaf values.
fn flatten(prefix: &str, v: &serde_json::Value, out: &mut Vec<(String, String)>) {
    match v {
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                let p = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&p, x, out);
            }
        }
        other => out.push((prefix.to_string(), other.to_string())),
    }
}

/// The dotted keys whose values differ between two configs, each with its
/// stored and its new value.
/// Settings added to gaitlab after jobs were run with it, and the value
/// that gives the behaviour those jobs had: a stored config without the key
/// ran with that value.
pub const ADDED_KEYS: [(&str, &str); 2] = [
    ("es.starts", "1"),
    ("env.sim.robot", "\"assets/a1/robot.yaml\""),
];

/// Settings gaitlab no longer writes, whose stored values had no effect:
/// the learners' own budgets, which the job's `total_steps` (stored at the
/// top level) always overrode.
pub const RETIRED_KEYS: [&str; 2] = ["ppo.total_steps", "sac.total_steps"];

pub fn changed_keys(stored: &serde_json::Value, now: &serde_json::Value) -> Vec<String> {
    let (mut a, mut b) = (Vec::new(), Vec::new());
    flatten("", stored, &mut a);
    flatten("", now, &mut b);
    let mut a: std::collections::BTreeMap<_, _> = a
        .into_iter()
        .filter(|(k, _)| !RETIRED_KEYS.contains(&k.as_str()))
        .collect();
    for (key, value) in ADDED_KEYS {
        let parent = key.rsplit_once('.').map_or("", |p| p.0);
        let section_stored =
            parent.is_empty() || a.keys().any(|k| k.starts_with(&format!("{parent}.")));
        if section_stored && !a.contains_key(key) {
            a.insert(key.to_string(), value.to_string());
        }
    }
    let b: std::collections::BTreeMap<_, _> = b.into_iter().collect();
    let keys: std::collections::BTreeSet<&String> = a.keys().chain(b.keys()).collect();
    keys.into_iter()
        .filter(|k| a.get(*k) != b.get(*k))
        .map(|k| {
            format!(
                "{k}: {} -> {}",
                a.get(k).map_or("(absent)", |s| s.as_str()),
                b.get(k).map_or("(absent)", |s| s.as_str())
            )
        })
        .collect()
}

/// Whether the changed dotted key at the start of `change` can change
/// `job`'s numbers: another learner's section (`sac.*` for EEPPO), and the
/// ES's and the generator's sections for an arm without them, cannot. The
/// stored config keeps every section (as the job was started), so that a
/// check reads them all; only these are compared.
pub fn decides_numbers_of(change: &str, job: Job) -> bool {
    let section = change.split(['.', ':']).next().unwrap_or("");
    let learner = job.algorithm.learner().kind;
    if section != learner
        && crate::rl::learner::LEARNERS
            .iter()
            .any(|r| r.kind == section)
    {
        return false;
    }
    match section {
        "es" | "es_schedule" => job.algorithm.uses_es(),
        "ftg" => job.algorithm.uses_ftg(),
        _ => true,
    }
}

/// Checks the job directory's stored effective config against `cfg` (and
/// writes it when the directory has none yet).
pub fn check_config(cfg: &ExperimentConfig, job: Job, dir: &Path) -> Result<()> {
    let now = effective_config(cfg, job)?;
    let path: PathBuf = dir.join(JOB_CONFIG);
    if compare_config(cfg, job, dir)? {
        return Ok(());
    }
    let text = serde_json::to_string_pretty(&now).map_err(ExperimentError::internal)?;
    crate::io::write_atomic(&path, text.as_bytes()).map_err(|e| ExperimentError::at(&path, e))
}

/// The settings check of `check_config` without writing anything: Ok(true)
/// when the job's stored settings are the experiment file's, Ok(false)
/// when it has none yet, the error naming the changed keys otherwise.
pub fn compare_config(cfg: &ExperimentConfig, job: Job, dir: &Path) -> Result<bool> {
    let now = effective_config(cfg, job)?;
    if let Some(stored) = stored_config(dir)? {
        let changed = relevant_changes(&stored, &now, job);
        if !changed.is_empty() {
            return Err(ExperimentError::Invalid(format!(
                "{}: the job ran with other settings than the experiment file gives now ({}); \
                 restore them, or start this job alone afresh with `gaitlab experiment FILE --job {} --restart` \
                 (its results so far are deleted; other jobs are kept)",
                dir.display(),
                changed.join("; "),
                job.id()
            )));
        }
        return Ok(true);
    }
    // A checkpoint without the settings it ran with would resume with
    // whatever the experiment file says now.
    let checkpoint = dir.join(super::job_dir::CHECKPOINT);
    if checkpoint.exists() {
        return Err(ExperimentError::Invalid(format!(
            "{}: the job has a checkpoint but no {JOB_CONFIG}, so nothing shows which settings \
             it ran with; start it afresh with `gaitlab experiment FILE --job {} --restart` \
             (its results so far are deleted)",
            dir.display(),
            job.id()
        )));
    }
    Ok(false)
}

#[cfg(test)]
mod tests {
    use super::changed_keys;

    #[test]
    fn the_learners_retired_budgets_are_no_change() {
        // Job configs stored before the budget had one source carry
        // ppo.total_steps; the job's budget is the top-level total_steps.
        let stored = serde_json::json!({"ppo": {"total_steps": 1000000, "gamma": 0.99}, "total_steps": 300000});
        let now = serde_json::json!({"ppo": {"gamma": 0.99}, "total_steps": 300000});
        assert!(changed_keys(&stored, &now).is_empty());
        let longer = serde_json::json!({"ppo": {"gamma": 0.99}, "total_steps": 400000});
        assert_eq!(
            changed_keys(&stored, &longer),
            vec!["total_steps: 300000 -> 400000".to_string()]
        );
    }

    #[test]
    fn a_setting_added_later_at_its_old_behaviour_is_no_change() {
        let stored = serde_json::json!({"es": {"population": 20}, "seed": 1});
        let same = serde_json::json!({"es": {"population": 20, "starts": 1}, "seed": 1});
        assert!(changed_keys(&stored, &same).is_empty());
        let other = serde_json::json!({"es": {"population": 20, "starts": 4}, "seed": 1});
        assert_eq!(
            changed_keys(&stored, &other),
            vec!["es.starts: 1 -> 4".to_string()]
        );
        let seed = serde_json::json!({"es": {"population": 20, "starts": 1}, "seed": 2});
        assert_eq!(
            changed_keys(&stored, &seed),
            vec!["seed: 1 -> 2".to_string()]
        );
    }
}
