//! `gaitlab rescore RUN_DIR`: every finished job's final policy run again on
//! its own held-out protocol (evaluation only, no training), to add the
//! gait of each episode to records made before gaits were classified:
//! `final_episodes.csv` gains the gait columns, `final.json` the trot
//! success rate and gait counts, and `final_footfalls.csv` (the first
//! held-out episode's contacts) is written for the footfall diagram.
//!
//! Nothing is rewritten unless the new evaluation reproduces every value
//! the job recorded: each episode's columns of the old `final_episodes.csv`
//! and the old `final.json`, byte for byte as written. A mismatch is an
//! error naming the job and the first differing value, and the job's files
//! stay as they were. A final policy written before checkpoints had
//! manifests (2026-12-16) is sealed once it reproduces them: its
//! `manifest.json` is written, and it loads everywhere else from then on.

use std::path::{Path, PathBuf};

use crate::experiment::error::{ExperimentError, Result};
use crate::experiment::evaluation::{
    episodes_csv, evaluate_protocol, EPISODES_COLUMNS_BEFORE_GAITS,
};
use crate::experiment::job_dir::{finished_job_dirs, FinalRecord, FINAL, FOOTFALLS};
use crate::io::write_atomic;
use crate::results::render::StoredJob;

/// What rescoring did to one job.
#[derive(Debug, Clone, PartialEq)]
pub struct Rescored {
    pub job: PathBuf,
    /// Held-out episodes re-evaluated (0: the job predates the protocol).
    pub episodes: usize,
    /// Their trot success rate.
    pub trot_success_rate: Option<f64>,
    /// Whether any file changed (false: the records already had gaits).
    pub changed: bool,
    /// Whether its final policy, written before checkpoints had manifests,
    /// was sealed (its manifest written) because it reproduced the records.
    pub sealed: bool,
}

/// The cells of `line` before the gait columns.
fn before_gaits(line: &str) -> String {
    line.split(',')
        .take(EPISODES_COLUMNS_BEFORE_GAITS)
        .collect::<Vec<_>>()
        .join(",")
}

/// The keys of a final record that rescoring computes: the gaits and
/// what follows from them (recomputed, never compared).
const GAIT_KEYS: [&str; 3] = ["gait", "gaits", "trot_success_rate"];

/// `value` without the `GAIT_KEYS`, at any depth.
fn without_gaits(value: &serde_json::Value) -> serde_json::Value {
    use serde_json::Value;
    match value {
        Value::Object(o) => Value::Object(
            o.iter()
                .filter(|(k, _)| !GAIT_KEYS.contains(&k.as_str()))
                .map(|(k, v)| (k.clone(), without_gaits(v)))
                .collect(),
        ),
        Value::Array(a) => Value::Array(a.iter().map(without_gaits).collect()),
        v => v.clone(),
    }
}

/// `new` agrees with `old` on every key `old` has (recursively; `old`
/// without its gaits); the first difference otherwise, as a path.
fn agrees(old: &serde_json::Value, new: &serde_json::Value, at: &str) -> Option<String> {
    use serde_json::Value;
    match (old, new) {
        (Value::Object(o), Value::Object(n)) => o.iter().find_map(|(k, v)| match n.get(k) {
            Some(w) => agrees(v, w, &format!("{at}.{k}")),
            None => Some(format!("{at}.{k}: missing")),
        }),
        _ if old == new => None,
        _ => Some(format!("{at}: recorded {old}, now {new}")),
    }
}

fn mismatch(job: &Path, what: String) -> ExperimentError {
    ExperimentError::Invalid(format!(
        "{}: the re-evaluation does not reproduce the job's records ({what}); nothing was \
         rewritten",
        job.display()
    ))
}

/// Rescores one finished job (see the module's documentation).
pub fn rescore_job(dir: &Path, threads: usize) -> Result<Rescored> {
    // A final policy from before manifests loads here only: it is sealed
    // below once its re-evaluation reproduces every recorded value.
    let job = crate::rl::checkpoint::allowing_unsealed(|| StoredJob::load(dir))?;
    let protocol = &job.cfg.evaluation;
    let e = evaluate_protocol(
        protocol,
        &job.cfg.env,
        &job.a1,
        job.ftg.clone(),
        job.policy.as_ref(),
        threads,
    )?;
    let final_path = dir.join(FINAL);
    let old_text =
        crate::io::read_record(&final_path).map_err(|err| ExperimentError::at(&final_path, err))?;
    let old: serde_json::Value = serde_json::from_str(&old_text)
        .map(|v| without_gaits(&v))
        .map_err(|err| ExperimentError::file("final record", &final_path, err))?;
    let mut record: FinalRecord = serde_json::from_value(old.clone())
        .map_err(|err| ExperimentError::file("final record", &final_path, err))?;
    if record.held_out.episodes > 0 {
        record.held_out = e.summary.clone();
    }
    if let Some((nominal, _)) = &e.nominal {
        record.evaluation = nominal.clone();
    }
    let new = serde_json::to_value(&record).map_err(ExperimentError::internal)?;
    if let Some(diff) = agrees(&old, &new, "final.json") {
        return Err(mismatch(dir, diff));
    }
    let episodes_path = dir.join(crate::experiment::job_dir::FINAL_EPISODES);
    let new_episodes = episodes_csv(&e.episodes, protocol.min_speed);
    let old_episodes = crate::io::read_record(&episodes_path).ok();
    if let Some(old) = &old_episodes {
        episodes_agree(dir, old, &new_episodes)?;
    }
    let footfalls = e.footfalls_csv();
    let json = serde_json::to_string_pretty(&record).map_err(ExperimentError::internal)?;
    let mut changed = false;
    // A record without final_episodes.csv (before the protocol) gets none.
    let mut writes = vec![(final_path, json), (dir.join(FOOTFALLS), footfalls)];
    if old_episodes.is_some() {
        writes.push((episodes_path, new_episodes));
    }
    for (path, text) in writes {
        if crate::io::read_record(&path).ok().as_deref() != Some(text.as_str()) {
            write_atomic(&path, text.as_bytes()).map_err(|err| ExperimentError::at(&path, err))?;
            changed = true;
        }
    }
    let policy = dir.join(crate::experiment::job_dir::POLICY);
    let sealed = !crate::rl::checkpoint::verify(&policy)?;
    if sealed {
        crate::rl::checkpoint::seal(&policy)?;
    }
    Ok(Rescored {
        sealed,
        job: dir.to_path_buf(),
        episodes: e.episodes.len(),
        trot_success_rate: e
            .summary
            .trot_success_rate
            .filter(|_| !e.episodes.is_empty()),
        changed,
    })
}

/// The recorded final_episodes.csv against the re-evaluated one, line by
/// line up to the gait columns (which older records lack).
fn episodes_agree(dir: &Path, old: &str, new_episodes: &str) -> Result<()> {
    let (o, n): (Vec<&str>, Vec<&str>) = (old.lines().collect(), new_episodes.lines().collect());
    if o.len() != n.len() {
        return Err(mismatch(
            dir,
            format!(
                "final_episodes.csv: {} rows recorded, {} now",
                o.len(),
                n.len()
            ),
        ));
    }
    for (i, (a, b)) in o.iter().zip(&n).enumerate() {
        if before_gaits(a) != before_gaits(b) {
            return Err(mismatch(
                dir,
                format!("final_episodes.csv line {}: recorded {a}, now {b}", i + 1),
            ));
        }
    }
    Ok(())
}

/// Rescores every finished job of `run_dir` that has a final policy, one
/// after another (each on `threads` threads); `progress` hears of each.
pub fn rescore_run(
    run_dir: &Path,
    threads: usize,
    progress: &mut dyn FnMut(&Rescored),
) -> Result<Vec<Rescored>> {
    let jobs: Vec<PathBuf> = finished_job_dirs(run_dir)?
        .into_iter()
        .filter(|j| j.join(crate::experiment::job_dir::POLICY).is_dir())
        .collect();
    if jobs.is_empty() {
        return Err(ExperimentError::Invalid(format!(
            "{}: no finished job with a final_policy (give an experiment's results directory, \
             RUN_DIR, whose jobs are RUN_DIR/ALG/seedK)",
            run_dir.display()
        )));
    }
    let mut out = Vec::new();
    for j in jobs {
        let r = rescore_job(&j, threads)?;
        progress(&r);
        out.push(r);
    }
    Ok(out)
}
