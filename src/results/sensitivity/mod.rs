//! `gaitlab sensitivity RUN_DIR FILE`: the final policies of an experiment,
//! without retraining, in worlds that depart one at a time from the one
//! they were trained in (another world profile, gravity, friction, solver
//! iterations, start height, the termination rule). Each job meets the same
//! held-out starts in every variant; per job and variant: success, speed,
//! end reasons, trot success and the gait (`crate::gait`). Then which of
//! the comparisons
//! between arms keep their direction and significance in each variant.
//!
//! Resumable: one record per job and variant under `OUT/rows/`, written
//! atomically; the tables are made from the records and the sensitivity
//! file alone, and the file is kept beside them (`OUT/sensitivity.yaml`),
//! so `gaitlab tables RUN_DIR` remakes them without a run. A record of an
//! older format (before trot success) is recomputed, never read as one
//! without trots.

/// The sensitivity file `gaitlab sensitivity` reads by default.
pub const DEFAULT_FILE: &str = "experiments/sensitivity.yaml";
/// Its text, embedded.
const BUNDLED_DEFAULT: &str = include_str!("../../../experiments/sensitivity.yaml");
/// The sensitivity file a run used, copied into its output directory
/// beside `rows/`: what the tables are made from.
pub const RECORD: &str = "sensitivity.yaml";
/// The run's log beside them: one time-stamped line per record computed
/// (records already there are not computed again, nor logged).
pub const LOG: &str = "sensitivity.log";

use crate::experiment::error::{ExperimentError, Result};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

mod sim_to_sim;
mod tables;
pub use tables::{write_tables, write_tables_to};

use super::render::StoredJob;
use super::run_log::RunLog;
use crate::env::{EndReason, EnvConfig};
use crate::experiment::evaluation::{
    evaluate_from, held_out_starts, per_start, success, trot_success, EvalSummary,
};
use crate::gait::GaitAnalysis;

/// A sensitivity file.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensitivityConfig {
    /// Held-out starts per job and variant (the stream of each job's own
    /// evaluation protocol, so `trained` repeats its final evaluation).
    #[serde(default = "default_starts")]
    pub starts: usize,
    /// The departures, each a partial `env:` mapping laid over the job's
    /// own environment (mappings merge, other values replace).
    pub variants: Vec<Variant>,
    /// Arm pairs whose comparison is checked in every variant.
    #[serde(default)]
    pub comparisons: Vec<[String; 2]>,
}

fn default_starts() -> usize {
    20
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Variant {
    pub name: String,
    #[serde(default)]
    pub about: String,
    #[serde(default = "empty_mapping")]
    pub env: serde_yaml_ng::Value,
}

fn empty_mapping() -> serde_yaml_ng::Value {
    serde_yaml_ng::Value::Mapping(Default::default())
}

/// One job in one variant.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Row {
    pub algorithm: String,
    pub seed: u64,
    pub variant: String,
    pub episodes: usize,
    pub success_rate: f64,
    /// Share of the starts that are trot successes (`trot_success`).
    pub trot_success_rate: f64,
    pub mean_speed: f64,
    pub mean_length: f64,
    pub end_reasons: BTreeMap<String, usize>,
    /// The gaits of the episodes long enough to classify.
    pub gaits: Vec<GaitAnalysis>,
    /// Mean over the episodes of each one's roll and pitch standard
    /// deviation, rad (absent in records made before they were kept).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roll_std: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pitch_std: Option<f64>,
}

/// The variants the sim-to-sim table sets side by side: the world the
/// policies were trained in, and that world in the other engine, MuJoCo
/// for Bullet-trained policies (`experiments/sensitivity.yaml`), Bullet for
/// MuJoCo-trained ones (`experiments/sensitivity_mujoco.yaml`), with the
/// other engine's name. Their records must hold the roll and pitch spread;
/// older ones are recomputed.
pub const TRAINED: &str = "trained";
pub const OTHER_ENGINE: [(&str, &str, &str); 2] = [
    ("engine_mujoco", "Bullet", "MuJoCo"),
    ("engine_bullet", "MuJoCo", "Bullet"),
];

/// Whether a record can stand for its variant.
fn current(row: &Row, variant: &str) -> bool {
    let paired = variant == TRAINED || OTHER_ENGINE.iter().any(|(v, _, _)| *v == variant);
    !paired || (row.roll_std.is_some() && row.pitch_std.is_some())
}

/// A record under `rows/` in the current format, or None (missing, or of
/// an older format: to be recomputed).
fn read_row(path: &Path) -> Option<Row> {
    serde_json::from_str(&crate::io::read_record(path).ok()?).ok()
}

impl SensitivityConfig {
    pub fn from_file(path: &Path) -> Result<Self> {
        Self::from_text(&Self::text(path)?, path)
    }

    /// The file's text; the default file is embedded too, for gaitlab run
    /// from elsewhere.
    fn text(path: &Path) -> Result<String> {
        if path == Path::new(DEFAULT_FILE) && !path.exists() {
            Ok(BUNDLED_DEFAULT.to_string())
        } else {
            Ok(crate::io::read_yaml(path, "sensitivity file")?)
        }
    }

    /// Parses and checks `text`, read from `path` (named in errors).
    fn from_text(text: &str, path: &Path) -> Result<Self> {
        let cfg: Self = serde_yaml_ng::from_str(text)
            .map_err(|e| ExperimentError::file("sensitivity file", path, e))?;
        if cfg.starts == 0 || cfg.variants.is_empty() {
            return Err(ExperimentError::Invalid(format!(
                "sensitivity file {}: starts and variants must not be empty",
                path.display()
            )));
        }
        let mut seen = std::collections::HashSet::new();
        for v in &cfg.variants {
            if v.name.is_empty() || v.name.contains(['/', '\\', ' ']) || !seen.insert(&v.name) {
                return Err(ExperimentError::Invalid(format!(
                    "sensitivity file {}: variant name '{}' must be unique, non-empty, without / or spaces",
                    path.display(),
                    v.name
                )));
            }
        }
        Ok(cfg)
    }
}

/// Lays `overlay` over `base`: mappings merge key by key, anything else
/// replaces.
fn merge(base: &mut serde_yaml_ng::Value, overlay: &serde_yaml_ng::Value) {
    use serde_yaml_ng::Value;
    match (base, overlay) {
        (Value::Mapping(b), Value::Mapping(o)) => {
            for (k, v) in o {
                match b.get_mut(k) {
                    Some(slot) => merge(slot, v),
                    None => {
                        b.insert(k.clone(), v.clone());
                    }
                }
            }
        }
        (slot, v) => *slot = v.clone(),
    }
}

/// The job's environment with a variant laid over it; errors name the
/// variant.
pub fn variant_env(base: &EnvConfig, variant: &Variant) -> Result<EnvConfig> {
    let mut value = serde_yaml_ng::to_value(base).map_err(ExperimentError::internal)?;
    // A profile name for `sim` replaces the whole mapping: the profile's
    // world with the job's own robot.
    let mut overlay = variant.env.clone();
    if let Some(serde_yaml_ng::Value::String(name)) = overlay.get("sim").cloned() {
        let robot = serde_yaml_ng::to_value(&base.sim.robot).map_err(ExperimentError::internal)?;
        let mut sim = serde_yaml_ng::Mapping::new();
        sim.insert("profile".into(), name.into());
        sim.insert("robot".into(), robot);
        if let Some(v) = value.get_mut("sim") {
            *v = serde_yaml_ng::Value::Mapping(sim);
        }
        if let Some(o) = overlay.as_mapping_mut() {
            o.remove("sim");
        }
    }
    merge(&mut value, &overlay);
    let refused = |e: &dyn std::fmt::Display| format!("variant '{}': env: {e}", variant.name);
    let env: EnvConfig =
        serde_yaml_ng::from_value(value).map_err(|e| ExperimentError::Invalid(refused(&e)))?;
    env.check()
        .map_err(|e| ExperimentError::Invalid(refused(&e)))?;
    Ok(env)
}

/// Finished jobs with a final policy under a run directory, sorted.
fn job_dirs(run_dir: &Path) -> Result<Vec<PathBuf>> {
    Ok(crate::experiment::job_dir::finished_job_dirs(run_dir)?
        .into_iter()
        .filter(|job| job.join(crate::experiment::job_dir::POLICY).is_dir())
        .collect())
}

/// One job in one variant: its held-out starts, in parallel on `threads`.
fn run_one(job: &StoredJob, variant: &Variant, starts: usize, threads: usize) -> Result<Row> {
    let env = variant_env(&job.cfg.env, variant)?;
    let protocol = &job.cfg.evaluation;
    let all = held_out_starts(&protocol.start, starts, protocol.seed);
    let results: Vec<EvalSummary> = per_start(&all, threads, |start| {
        evaluate_from(&env, &job.a1, job.ftg.clone(), job.policy.as_ref(), start).map(|r| r.0)
    })?;
    let n = results.len().max(1) as f64;
    let mut end_reasons: BTreeMap<String, usize> = EndReason::ALL
        .iter()
        .map(|r| (r.name().to_string(), 0))
        .collect();
    for e in &results {
        *end_reasons.entry(e.end.clone()).or_default() += 1;
    }
    let share =
        |f: &dyn Fn(&EvalSummary) -> bool| results.iter().filter(|e| f(e)).count() as f64 / n;
    Ok(Row {
        algorithm: String::new(),
        seed: 0,
        variant: variant.name.clone(),
        episodes: results.len(),
        success_rate: share(&|e| success(e, protocol.min_speed)),
        trot_success_rate: share(&|e| trot_success(e, protocol.min_speed)),
        mean_speed: results.iter().map(|e| e.speed).sum::<f64>() / n,
        mean_length: results.iter().map(|e| e.length as f64).sum::<f64>() / n,
        end_reasons,
        gaits: results.iter().filter_map(|e| e.gait).collect(),
        roll_std: Some(results.iter().map(|e| e.roll_std).sum::<f64>() / n),
        pitch_std: Some(results.iter().map(|e| e.pitch_std).sum::<f64>() / n),
    })
}

/// Runs every job of `run_dir` in every variant (records already in
/// `out/rows/` are kept), then writes the tables; returns the files written.
pub fn run(run_dir: &Path, file: &Path, out: &Path) -> Result<Vec<PathBuf>> {
    let text = SensitivityConfig::text(file)?;
    let cfg = SensitivityConfig::from_text(&text, file)?;
    let jobs = job_dirs(run_dir)?;
    if jobs.is_empty() {
        return Err(ExperimentError::Invalid(format!(
            "{}: no finished job with a final_policy",
            run_dir.display()
        )));
    }
    let rows_dir = out.join("rows");
    std::fs::create_dir_all(&rows_dir).map_err(|e| ExperimentError::at(&rows_dir, e))?;
    let record = out.join(RECORD);
    crate::io::write_atomic(&record, text.as_bytes())
        .map_err(|e| ExperimentError::at(&record, e))?;
    let threads = crate::experiment::runner::available_cores();
    let log = RunLog::new(&out.join(LOG));
    let total = jobs.len() * cfg.variants.len();
    let bar = indicatif::ProgressBar::new(total as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "sensitivity {bar:30} {pos}/{len} {msg} [{elapsed_precise} < {eta_precise}]",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    for dir in &jobs {
        let seed_name = dir
            .file_name()
            .unwrap_or_default()
            .to_string_lossy()
            .to_string();
        let algorithm = dir
            .parent()
            .and_then(|p| p.file_name())
            .unwrap_or_default()
            .to_string_lossy()
            .to_string();
        let seed: u64 = seed_name
            .strip_prefix("seed")
            .and_then(|s| s.parse().ok())
            .ok_or_else(|| ExperimentError::at(dir, "not a seedK directory"))?;
        let mut job = None;
        for variant in &cfg.variants {
            let path = rows_dir.join(format!("{algorithm}_{seed_name}_{}.json", variant.name));
            bar.set_message(format!("{algorithm}/{seed_name} {}", variant.name));
            if !read_row(&path).is_some_and(|r| current(&r, &variant.name)) {
                if job.is_none() {
                    job = Some(StoredJob::load(dir)?);
                }
                let job = job.as_ref().expect("loaded above");
                let mut row = run_one(job, variant, cfg.starts, threads)
                    .map_err(|e| ExperimentError::at(dir, e))?;
                row.algorithm = algorithm.clone();
                row.seed = seed;
                let json = serde_json::to_string_pretty(&row).map_err(ExperimentError::internal)?;
                crate::io::write_atomic(&path, json.as_bytes())
                    .map_err(|e| ExperimentError::at(&path, e))?;
                log.line(
                    &format!(
                        "[{}/{total}] {algorithm}/{seed_name} {}: success {:.2}, trot {:.2}, \
                         {:.3} m/s over {} starts",
                        bar.position() + 1,
                        variant.name,
                        row.success_rate,
                        row.trot_success_rate,
                        row.mean_speed,
                        row.episodes
                    ),
                    Some(&bar),
                )?;
            }
            bar.inc(1);
        }
    }
    bar.finish_and_clear();
    let mut written = vec![record];
    written.extend(write_tables(&cfg, out)?);
    Ok(written)
}

/// The sensitivity file recorded in `out` (a run's output directory), or
/// None when there is none (an output of a gaitlab that did not record it).
pub fn recorded(out: &Path) -> Result<Option<SensitivityConfig>> {
    let path = out.join(RECORD);
    if !path.is_file() {
        return Ok(None);
    }
    let text = crate::io::read_yaml(&path, "sensitivity file")?;
    SensitivityConfig::from_text(&text, &path).map(Some)
}

/// Reads every record under `from/rows/`.
fn read_rows(from: &Path) -> Result<Vec<Row>> {
    let dir = from.join("rows");
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map_err(|e| ExperimentError::at(&dir, e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    paths.sort();
    paths
        .iter()
        .map(|p| {
            let text = crate::io::read_record(p).map_err(|e| ExperimentError::at(p, e))?;
            serde_json::from_str(&text).map_err(|e| ExperimentError::at(p, e))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_world_profile_keeps_the_jobs_robot() {
        let aliengo =
            serde_yaml_ng::from_str("sim: {profile: metagym, robot: assets/aliengo/robot.yaml}\n")
                .unwrap();
        let base: EnvConfig = serde_yaml_ng::from_value(aliengo).unwrap();
        let variant = Variant {
            name: "world_gaitlab_v1".into(),
            about: String::new(),
            env: serde_yaml_ng::from_str("{sim: gaitlab_v1}").unwrap(),
        };
        let env = variant_env(&base, &variant).unwrap();
        assert_eq!(env.sim.robot, base.sim.robot);
        assert_eq!(env.sim.urdf, base.sim.urdf);
        assert_eq!(env.sim.base_height, 0.35, "the Aliengo's start height");
        assert!(env.sim.engine.cone_friction, "gaitlab_v1's world");
    }
}
