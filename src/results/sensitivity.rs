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
//! atomically; the tables are made from the records alone. A record of an
//! older format (before trot success) is recomputed, never read as one
//! without trots.

/// The sensitivity file `gaitlab sensitivity` reads by default.
pub const DEFAULT_FILE: &str = "experiments/sensitivity.yaml";
/// Its text, embedded.
const BUNDLED_DEFAULT: &str = include_str!("../../experiments/sensitivity.yaml");

use crate::experiment::error::{ExperimentError, Result};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::render::StoredJob;
use super::stats::{self, fisher_exact, wilson};
use crate::env::{EndReason, EnvConfig};
use crate::experiment::evaluation::{
    evaluate_from, held_out_starts, per_start, success, trot_success, EvalSummary,
};
use crate::gait::{GaitAnalysis, FEET};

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
}

/// A record under `rows/` in the current format, or None (missing, or of
/// an older format: to be recomputed).
fn read_row(path: &Path) -> Option<Row> {
    serde_json::from_str(&crate::io::read_record(path).ok()?).ok()
}

impl SensitivityConfig {
    pub fn from_file(path: &Path) -> Result<Self> {
        // The default file is embedded too, for gaitlab run from elsewhere.
        let text = if path == Path::new(DEFAULT_FILE) && !path.exists() {
            BUNDLED_DEFAULT.to_string()
        } else {
            crate::io::read_yaml(path, "sensitivity file")?
        };
        let cfg: Self = serde_yaml_ng::from_str(&text)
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
    })
}

/// Runs every job of `run_dir` in every variant (records already in
/// `out/rows/` are kept), then writes the tables; returns the files written.
pub fn run(run_dir: &Path, file: &Path, out: &Path) -> Result<Vec<PathBuf>> {
    let cfg = SensitivityConfig::from_file(file)?;
    let jobs = job_dirs(run_dir)?;
    if jobs.is_empty() {
        return Err(ExperimentError::Invalid(format!(
            "{}: no finished job with a final_policy",
            run_dir.display()
        )));
    }
    let rows_dir = out.join("rows");
    std::fs::create_dir_all(&rows_dir).map_err(|e| ExperimentError::at(&rows_dir, e))?;
    let threads = crate::experiment::runner::available_cores();
    let bar = indicatif::ProgressBar::new((jobs.len() * cfg.variants.len()) as u64);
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
            if read_row(&path).is_none() {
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
            }
            bar.inc(1);
        }
    }
    bar.finish_and_clear();
    write_tables(&cfg, out)
}

/// Reads every record under `out/rows/`.
fn read_rows(out: &Path) -> Result<Vec<Row>> {
    let dir = out.join("rows");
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

/// Circular mean of phases (cycles), NaN if none is finite.
fn circular_mean(v: &[f64]) -> f64 {
    let (s, c) = v
        .iter()
        .filter(|x| x.is_finite())
        .fold((0.0, 0.0), |(s, c), p| {
            let a = 2.0 * std::f64::consts::PI * p;
            (s + a.sin(), c + a.cos())
        });
    if s == 0.0 && c == 0.0 {
        return f64::NAN;
    }
    (s.atan2(c) / (2.0 * std::f64::consts::PI)).rem_euclid(1.0)
}

fn cell(x: f64, digits: usize) -> String {
    if x.is_finite() {
        format!("{x:.digits$}")
    } else {
        "-".into()
    }
}

/// sensitivity.md and sensitivity.csv (and gait.md from the first
/// variant, the world the policies were trained in) from the records.
pub fn write_tables(cfg: &SensitivityConfig, out: &Path) -> Result<Vec<PathBuf>> {
    let rows = read_rows(out)?;
    let mut arms: Vec<String> = rows.iter().map(|r| r.algorithm.clone()).collect();
    arms.sort();
    arms.dedup();
    let find = |arm: &str, variant: &str| -> Vec<&Row> {
        rows.iter()
            .filter(|r| r.algorithm == arm && r.variant == variant)
            .collect()
    };
    use crate::experiment::evaluation::seed_succeeds;
    let succeeded = |rs: &[&Row]| rs.iter().filter(|r| seed_succeeds(r.success_rate)).count();
    let trotted = |rs: &[&Row]| {
        rs.iter()
            .filter(|r| seed_succeeds(r.trot_success_rate))
            .count()
    };

    let mut csv = String::from(
        "algorithm,seed,variant,episodes,success_rate,trot_success_rate,mean_speed,mean_length,gait_episodes,trot_share,hind_drag_share",
    );
    for f in FEET {
        let _ = write!(csv, ",duty_{f}");
    }
    for f in &FEET[1..] {
        let _ = write!(csv, ",phase_{f}");
    }
    for r in EndReason::ALL.map(EndReason::name) {
        let _ = write!(csv, ",ends_{r}");
    }
    csv.push('\n');
    for r in &rows {
        let g = r.gaits.len().max(1) as f64;
        let _ = write!(
            csv,
            "{},{},{},{},{:.4},{:.4},{:.4},{:.1},{},{:.4},{:.4}",
            r.algorithm,
            r.seed,
            r.variant,
            r.episodes,
            r.success_rate,
            r.trot_success_rate,
            r.mean_speed,
            r.mean_length,
            r.gaits.len(),
            r.gaits.iter().filter(|m| m.is_trot()).count() as f64 / g,
            r.gaits.iter().filter(|m| m.hind_drag).count() as f64 / g,
        );
        for f in 0..4 {
            let _ = write!(
                csv,
                ",{}",
                cell(
                    stats::median(r.gaits.iter().map(|m| m.rhythm.duty[f]).collect()),
                    4
                )
            );
        }
        for f in 1..4 {
            let p: Vec<f64> = r.gaits.iter().map(|m| m.rhythm.phase[f]).collect();
            let _ = write!(csv, ",{}", cell(circular_mean(&p), 4));
        }
        for e in EndReason::ALL.map(EndReason::name) {
            let _ = write!(csv, ",{}", r.end_reasons.get(e).copied().unwrap_or(0));
        }
        csv.push('\n');
    }

    let mut md = String::from(
        "# Sensitivity of the final policies (no retraining)\n\n\
         Each cell: seeds that succeed (at least half of their held-out starts reach the time limit at \
         >= 0.5 m/s) of seeds, the Wilson 95 % interval of that share, and the mean success rate over seeds; \
         then, after \"trot\", the same for trot success (a success whose gait is a trot, `gaitlab::gait`); \
         an arm of one seed is an observation, without an interval. The first variant is the world the policies were trained in.\n\n| variant |",
    );
    for a in &arms {
        let _ = write!(md, " {a} |");
    }
    md.push_str("\n|---|");
    md.push_str(&"---|".repeat(arms.len()));
    md.push('\n');
    for v in &cfg.variants {
        let _ = write!(md, "| {} |", v.name);
        for a in &arms {
            let rs = find(a, &v.name);
            if rs.is_empty() {
                md.push_str(" - |");
                continue;
            }
            let (k, n) = (succeeded(&rs), rs.len());
            let (lo, hi) = wilson(k, n, 1.96);
            let mean = rs.iter().map(|r| r.success_rate).sum::<f64>() / n as f64;
            let kt = trotted(&rs);
            let (tlo, thi) = wilson(kt, n, 1.96);
            let tmean = rs.iter().map(|r| r.trot_success_rate).sum::<f64>() / n as f64;
            if n == 1 {
                // One seed is an observation: no interval.
                let _ = write!(md, " {k}/1 {mean:.2}; trot {kt}/1 {tmean:.2} (n = 1) |");
            } else {
                let _ = write!(
                    md,
                    " {k}/{n} [{lo:.2}, {hi:.2}] {mean:.2}; trot {kt}/{n} [{tlo:.2}, {thi:.2}] {tmean:.2} |"
                );
            }
        }
        md.push('\n');
    }
    md.push_str("\nVariants:\n\n");
    for v in &cfg.variants {
        // In flow style, one line (JSON is YAML).
        let overlay = serde_json::to_string(&v.env).unwrap_or_default();
        let _ = writeln!(md, "- `{}`: {} (`env: {}`)", v.name, v.about, overlay);
    }
    if !cfg.comparisons.is_empty() {
        md.push_str(
            "\n## Which comparisons survive\n\nSeeds succeeded, A against B, and Fisher's exact test (two-sided). \
             A comparison survives a variant when its direction is the one in the training world and p < 0.05 \
             in both.\n\n| A | B | variant | A | B | p | survives |\n|---|---|---|---:|---:|---:|---|\n",
        );
        let reference = &cfg.variants[0].name;
        for [a, b] in &cfg.comparisons {
            let counts = |v: &str| {
                let (ra, rb) = (find(a, v), find(b, v));
                (succeeded(&ra), ra.len(), succeeded(&rb), rb.len())
            };
            let (ka0, na0, kb0, nb0) = counts(reference);
            if na0 == 0 || nb0 == 0 {
                continue;
            }
            let sign = |ka: usize, na: usize, kb: usize, nb: usize| {
                (ka as f64 / na as f64 - kb as f64 / nb as f64).signum()
            };
            let p0 = fisher_exact(ka0, na0, kb0, nb0);
            for v in &cfg.variants {
                let (ka, na, kb, nb) = counts(&v.name);
                if na == 0 || nb == 0 {
                    continue;
                }
                let p = fisher_exact(ka, na, kb, nb);
                let survives =
                    p0 < 0.05 && p < 0.05 && sign(ka, na, kb, nb) == sign(ka0, na0, kb0, nb0);
                let _ = writeln!(
                    md,
                    "| {a} | {b} | {} | {ka}/{na} | {kb}/{nb} | {p:.3} | {} |",
                    v.name,
                    if p0 >= 0.05 {
                        "not significant in the training world"
                    } else if survives {
                        "yes"
                    } else {
                        "no"
                    }
                );
            }
        }
    }

    // The gait in the training world.
    let reference = &cfg.variants[0].name;
    let mut gait = format!(
        "# Gait of the final policies ({reference}, held-out starts)\n\n\
         From the foot contacts of each held-out episode after its first {} s, when at least {} s \
         more remain (`gaitlab::gait`: the stepping frequency searched over {}-{} Hz, each foot's duty \
         factor and phase behind FR, a label from the phases within {} cycle of a template). A seed \
         trots when at least half of its classified episodes are trots. A hind foot drags when it \
         never leaves the ground while another foot steps, or its swings clear the ground by less \
         than {} m (median); swing clearance: the median over a seed's episodes of each episode's \
         median swing height above lift-off, m; stance slip: the same of the mean horizontal foot \
         speed while down, m/s. Duty factors and phases: medians over seeds of each seed's median \
         (duty) and circular mean (phase, cycles behind FR). Gaits: the classified episodes of all \
         seeds by label.\n\n\
         | arm | seeds | seeds that trot | seeds dragging a hind foot | gaits (episodes) | duty FR | duty FL | duty RR | duty RL | phase FL | phase RR | phase RL | clearance RR | clearance RL | slip RR | slip RL |\n\
         |---|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
        crate::gait::SETTLE_S,
        crate::gait::MIN_DURATION_S,
        crate::gait::FREQUENCY_RANGE.0,
        crate::gait::FREQUENCY_RANGE.1,
        crate::gait::TEMPLATE_TOLERANCE,
        crate::gait::DRAG_CLEARANCE,
    );
    for a in &arms {
        let rs: Vec<&Row> = find(a, reference)
            .into_iter()
            .filter(|r| !r.gaits.is_empty())
            .collect();
        let n_all = find(a, reference).len();
        let share = |r: &Row, f: &dyn Fn(&GaitAnalysis) -> bool| {
            r.gaits.iter().filter(|m| f(m)).count() as f64 / r.gaits.len() as f64
        };
        let trots = rs
            .iter()
            .filter(|r| share(r, &|m| m.is_trot()) >= 0.5)
            .count();
        let drags = rs
            .iter()
            .filter(|r| share(r, &|m| m.hind_drag) >= 0.5)
            .count();
        let labels: Vec<String> = crate::gait::Gait::ALL
            .iter()
            .filter_map(|g| {
                let k: usize = rs
                    .iter()
                    .map(|r| r.gaits.iter().filter(|m| m.gait == *g).count())
                    .sum();
                (k > 0).then(|| format!("{} {k}", g.name()))
            })
            .collect();
        let _ = write!(
            gait,
            "| {a} | {} of {n_all} with gait data | {trots} | {drags} | {} |",
            rs.len(),
            labels.join(", ")
        );
        let per_seed_median = |value: &dyn Fn(&GaitAnalysis) -> f64| -> f64 {
            stats::median(
                rs.iter()
                    .map(|r| {
                        stats::median(
                            r.gaits
                                .iter()
                                .map(value)
                                .filter(|v| v.is_finite())
                                .collect(),
                        )
                    })
                    .filter(|v| v.is_finite())
                    .collect(),
            )
        };
        for f in 0..4 {
            let _ = write!(
                gait,
                " {} |",
                cell(per_seed_median(&|m| m.rhythm.duty[f]), 2)
            );
        }
        for f in 1..4 {
            let per_seed: Vec<f64> = rs
                .iter()
                .map(|r| {
                    circular_mean(
                        &r.gaits
                            .iter()
                            .map(|m| m.rhythm.phase[f])
                            .collect::<Vec<_>>(),
                    )
                })
                .collect();
            let m = circular_mean(&per_seed);
            let _ = write!(gait, " {} |", cell(m, 2));
        }
        for f in [2, 3] {
            let _ = write!(
                gait,
                " {} |",
                cell(per_seed_median(&|m| m.feet.swing_clearance[f]), 3)
            );
        }
        for f in [2, 3] {
            let _ = write!(
                gait,
                " {} |",
                cell(per_seed_median(&|m| m.feet.stance_slip[f]), 3)
            );
        }
        gait.push('\n');
    }
    let mut written = Vec::new();
    for (name, text) in [
        ("sensitivity.csv", csv),
        ("sensitivity.md", md),
        ("gait.md", gait),
    ] {
        let path = out.join(name);
        crate::io::write_atomic(&path, text.as_bytes())
            .map_err(|e| ExperimentError::at(&path, e))?;
        written.push(path);
    }
    Ok(written)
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
