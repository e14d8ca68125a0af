//! The reader of finished jobs for the tables and the report: each job's
//! records (final.json, eval.csv, the held-out episodes, the trajectory,
//! its timing), arms in their presentation order, and the rules read off
//! them (a seed succeeds, trots, converges).

use std::path::{Path, PathBuf};

use crate::experiment::error::{ExperimentError, Result};
use crate::experiment::evaluation::seed_succeeds;
use crate::experiment::job_dir::{finished_job_dirs, FinalRecord, FINAL};

/// A job's stored results.
pub struct JobResults {
    /// The job's directory.
    pub dir: PathBuf,
    pub algorithm: String,
    pub seed: u64,
    pub record: FinalRecord,
    pub eval: Vec<EvalRow>,
    pub trajectory: Vec<TrajectoryRow>,
    /// The final held-out episodes (final_episodes.csv; empty in records
    /// older than the protocol).
    pub episodes: Vec<EpisodeRow>,
    /// Wall-clock seconds the job trained (timing.csv; None without it).
    pub wall_seconds: Option<f64>,
    pub episode_steps: usize,
    /// The experiment's `evaluation.min_speed`.
    pub min_speed: f64,
}

/// One evaluation of eval.csv, as the tables and figures read it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EvalRow {
    pub learner_steps: f64,
    /// The nominal start's episode return.
    pub ret: f64,
    /// Environment steps with the ES's included (absent in older runs).
    pub total_env_steps: Option<f64>,
    /// Share of the held-out starts that succeed (absent in older runs).
    pub held_out_success_rate: Option<f64>,
    /// Share that are trot successes (absent in runs before gaits).
    pub held_out_trot_success_rate: Option<f64>,
    /// Mean return over the held-out starts (absent in older runs).
    pub held_out_return: Option<f64>,
}

/// One control step of final_trajectory.csv.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrajectoryRow {
    pub t: f64,
    pub x: f64,
    pub roll: f64,
    pub pitch: f64,
    pub roll_rate: f64,
    pub pitch_rate: f64,
    /// Each foot's (x, z) in the body frame, in [`FEET`] order.
    pub feet: [(f64, f64); 4],
}

/// One held-out episode of final_episodes.csv: whether it succeeded, and
/// the body's roll and pitch over it (rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpisodeRow {
    pub success: bool,
    /// Success with a trot (absent in records made before gaits were).
    pub trot_success: Option<bool>,
    pub roll_std: f64,
    pub roll_max: f64,
    pub pitch_std: f64,
    pub pitch_max: f64,
}

/// The feet as final_trajectory.csv names them.
pub const FEET: [&str; 4] = ["FR", "FL", "RR", "RL"];

/// A CSV file's rows of numbers (true/false read as 1/0) under its header;
/// the columns named in `text` are not read (NaN in the rows).
pub(crate) struct Csv {
    path: PathBuf,
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Csv {
    pub(crate) fn read(path: &Path, text: &[&str]) -> Result<Self> {
        let content = crate::io::read_record(path).map_err(|e| ExperimentError::at(path, e))?;
        let mut lines = content.lines();
        let header: Vec<String> = lines
            .next()
            .unwrap_or("")
            .split(',')
            .map(String::from)
            .collect();
        let skip: Vec<bool> = header.iter().map(|h| text.contains(&h.as_str())).collect();
        let rows = lines
            .enumerate()
            .map(|(i, l)| {
                l.split(',')
                    .enumerate()
                    .map(|(c, v)| match v {
                        _ if skip.get(c).copied().unwrap_or(false) => Ok(f64::NAN),
                        // A missing value (the gait columns of an episode
                        // too short to classify).
                        "" => Ok(f64::NAN),
                        "true" => Ok(1.0),
                        "false" => Ok(0.0),
                        v => match v.parse::<f64>() {
                            Ok(x) if x.is_finite() => Ok(x),
                            Ok(x) => Err(ExperimentError::at(
                                path,
                                format!(
                                    "line {}, column '{}': {x} (a record holds finite numbers)",
                                    i + 2,
                                    header.get(c).map_or("?", |h| h.as_str())
                                ),
                            )),
                            Err(e) => {
                                Err(ExperimentError::at(path, format!("line {}: {e}", i + 2)))
                            }
                        },
                    })
                    .collect()
            })
            .collect::<Result<_>>()?;
        Ok(Self {
            path: path.to_path_buf(),
            header,
            rows,
        })
    }

    /// Where `name` is in each row, if the file has it.
    pub(crate) fn optional(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// Where `name` is in each row; an error naming file and column if absent.
    pub(crate) fn required(&self, name: &str) -> Result<usize> {
        self.optional(name)
            .ok_or_else(|| ExperimentError::at(&self.path, format!("no column '{name}'")))
    }

    /// Each row as `T`, built by `make` from a reader of the row's columns.
    pub(crate) fn typed<T>(&self, make: impl Fn(&dyn Fn(usize) -> f64) -> T) -> Result<Vec<T>> {
        self.rows
            .iter()
            .enumerate()
            .map(|(i, row)| {
                if row.len() != self.header.len() {
                    return Err(ExperimentError::at(
                        &self.path,
                        format!(
                            "line {}: {} values under {} columns",
                            i + 2,
                            row.len(),
                            self.header.len()
                        ),
                    ));
                }
                Ok(make(&|c| row[c]))
            })
            .collect()
    }
}

fn eval_rows(path: &Path) -> Result<Vec<EvalRow>> {
    let csv = Csv::read(path, &[])?;
    let (steps, ret) = (csv.required("learner_steps")?, csv.required("return")?);
    let total = csv.optional("total_env_steps");
    let success = csv.optional("held_out_success_rate");
    let trot = csv.optional("held_out_trot_success_rate");
    let held_out_return = csv.optional("held_out_return");
    csv.typed(|at| EvalRow {
        learner_steps: at(steps),
        ret: at(ret),
        total_env_steps: total.map(at),
        held_out_success_rate: success.map(at),
        held_out_trot_success_rate: trot.map(at).filter(|v| v.is_finite()),
        held_out_return: held_out_return.map(at),
    })
}

fn episode_rows(path: &Path) -> Result<Vec<EpisodeRow>> {
    let csv = Csv::read(path, &["end", "gait"])?;
    let col = |name: &str| csv.required(name);
    let (success, roll_std, roll_max) = (col("success")?, col("roll_std")?, col("roll_max")?);
    let (roll_min, pitch_std) = (col("roll_min")?, col("pitch_std")?);
    let (pitch_max, pitch_min) = (col("pitch_max")?, col("pitch_min")?);
    let trot = csv.optional("trot_success");
    csv.typed(|at| EpisodeRow {
        success: at(success) == 1.0,
        trot_success: trot.map(|c| at(c) == 1.0),
        roll_std: at(roll_std),
        // The largest excursion either way, as the paper's "max".
        roll_max: at(roll_max).max(-at(roll_min)),
        pitch_std: at(pitch_std),
        pitch_max: at(pitch_max).max(-at(pitch_min)),
    })
}

/// A job's training time from its timing.csv: each row counts the seconds
/// since the start of that stretch of training (one process), so the job's
/// time is the sum of each stretch's last row. Work redone after a kill
/// (from the last checkpoint on) is not counted.
pub(crate) fn wall_seconds(path: &Path) -> Result<f64> {
    let csv = Csv::read(path, &[])?;
    let col = csv.required("wall_seconds_this_session")?;
    let v = csv.typed(|at| at(col))?;
    Ok((0..v.len())
        .filter(|&i| i + 1 == v.len() || v[i + 1] < v[i])
        .map(|i| v[i])
        .sum())
}

fn trajectory_rows(path: &Path) -> Result<Vec<TrajectoryRow>> {
    let csv = Csv::read(path, &[])?;
    let col = |name: &str| csv.required(name);
    let (t, x, roll, pitch) = (col("t")?, col("x")?, col("roll")?, col("pitch")?);
    let (roll_rate, pitch_rate) = (col("roll_rate")?, col("pitch_rate")?);
    let mut feet = [(0, 0); 4];
    for (f, leg) in feet.iter_mut().zip(FEET) {
        *f = (col(&format!("{leg}_x"))?, col(&format!("{leg}_z"))?);
    }
    csv.typed(|at| TrajectoryRow {
        t: at(t),
        x: at(x),
        roll: at(roll),
        pitch: at(pitch),
        roll_rate: at(roll_rate),
        pitch_rate: at(pitch_rate),
        feet: feet.map(|(fx, fz)| (at(fx), at(fz))),
    })
}

/// Every finished job under an experiment directory, sorted by algorithm
/// and seed.
pub fn load(dir: &Path) -> Result<Vec<JobResults>> {
    let settings = crate::io::read_record(&dir.join(crate::experiment::job_dir::EXPERIMENT_FILE))
        .ok()
        .and_then(|t| serde_yaml_ng::from_str::<crate::experiment::ExperimentConfig>(&t).ok());
    let episode_steps = settings.as_ref().map_or(600, |c| c.env.episode_steps);
    let min_speed = settings.as_ref().map_or(
        crate::experiment::evaluation::EvaluationConfig::default().min_speed,
        |c| c.evaluation.min_speed,
    );
    let mut out = finished_job_dirs(dir)?
        .iter()
        .map(|sd| load_job(sd, episode_steps, min_speed))
        .collect::<Result<Vec<_>>>()?;
    out.sort_by_key(|j| (presentation_rank(&j.algorithm), j.seed));
    same_schedule_per_arm(&out)?;
    Ok(out)
}

/// One finished job's records; the errors name the file at fault.
fn load_job(sd: &Path, episode_steps: usize, min_speed: f64) -> Result<JobResults> {
    let final_path = sd.join(FINAL);
    let text =
        crate::io::read_record(&final_path).map_err(|e| ExperimentError::at(&final_path, e))?;
    let record: FinalRecord =
        serde_json::from_str(&text).map_err(|e| ExperimentError::at(&final_path, e))?;
    if crate::experiment::Algorithm::named(&record.algorithm).is_none() {
        return Err(ExperimentError::at(
            &final_path,
            format!(
                "the record of an arm gaitlab does not have: '{}'",
                record.algorithm
            ),
        ));
    }
    // A job directory copied under another name would count twice.
    let named = (
        sd.parent()
            .and_then(Path::file_name)
            .map(|n| n.to_string_lossy().into_owned()),
        sd.file_name().map(|n| n.to_string_lossy().into_owned()),
    );
    let recorded = (
        Some(record.algorithm.clone()),
        Some(format!("seed{}", record.seed)),
    );
    if named != recorded {
        return Err(ExperimentError::at(
            &final_path,
            format!(
                "the record of {}/seed{}, in the directory of another job; a job directory \
                 copied or renamed would count as another seed (move it back, or delete it)",
                record.algorithm, record.seed
            ),
        ));
    }
    let eval_path = sd.join(crate::experiment::job_dir::EVAL);
    let eval = eval_rows(&eval_path)?;
    if eval.is_empty() {
        return Err(ExperimentError::at(
            &eval_path,
            "no evaluation rows, though the job has finished: its record is incomplete",
        ));
    }
    let trajectory = trajectory_rows(&sd.join(crate::experiment::job_dir::FINAL_TRAJECTORY))?;
    // Files that records older than the protocol (or than timing) lack.
    let optional = |name: &str| Some(sd.join(name)).filter(|p| p.exists());
    let wall_seconds = optional(crate::experiment::job_dir::TIMING)
        .map(|p| wall_seconds(&p))
        .transpose()?;
    let episodes = optional(crate::experiment::job_dir::FINAL_EPISODES)
        .map(|p| episode_rows(&p))
        .transpose()?
        .unwrap_or_default();
    Ok(JobResults {
        dir: sd.to_path_buf(),
        algorithm: record.algorithm.clone(),
        seed: record.seed,
        eval,
        trajectory,
        episodes,
        wall_seconds,
        record,
        episode_steps,
        min_speed,
    })
}

/// An arm's seeds share a budget and a schedule: curves of different
/// lengths are records of different runs.
fn same_schedule_per_arm(out: &[JobResults]) -> Result<()> {
    for pair in out.windows(2) {
        let (a, b) = (&pair[0], &pair[1]);
        if a.algorithm == b.algorithm && a.eval.len() != b.eval.len() {
            return Err(ExperimentError::Invalid(format!(
                "{} has {} evaluation rows and {} has {}: the seeds of one arm must share a \
                 budget and an evaluation schedule",
                a.dir.join(crate::experiment::job_dir::EVAL).display(),
                a.eval.len(),
                b.dir.join(crate::experiment::job_dir::EVAL).display(),
                b.eval.len()
            )));
        }
    }
    Ok(())
}

/// The jobs grouped by arm, the arms in their presentation order
/// (`presentation_rank`), each arm's jobs in the order given.
pub fn by_arm(jobs: &[JobResults]) -> std::collections::BTreeMap<usize, Vec<&JobResults>> {
    let mut by_alg = std::collections::BTreeMap::<usize, Vec<&JobResults>>::new();
    for j in jobs {
        by_alg
            .entry(presentation_rank(&j.algorithm))
            .or_default()
            .push(j);
    }
    by_alg
}

/// The rows' order: the paper's arms first, as the tables have always
/// listed them, then every other arm in the registry's order
/// (`Algorithm::all`), one rank per arm, so that no two arms share a row.
/// `load` admits only arms gaitlab has.
pub(crate) fn presentation_rank(alg: &str) -> usize {
    const PAPER_ORDER: [&str; 6] = [
        "eeppo",
        "eeppo_reuse",
        "sac",
        "ppo",
        "ppo_fixed_ftg",
        "sac_etg",
    ];
    PAPER_ORDER
        .iter()
        .position(|a| *a == alg)
        .or_else(|| {
            crate::experiment::Algorithm::all()
                .iter()
                .position(|a| a.name() == alg)
                .map(|i| PAPER_ORDER.len() + i)
        })
        .unwrap_or(usize::MAX)
}

/// Whether a job's final evaluation had held-out starts (records older than
/// the protocol have only the nominal start).
pub(crate) fn has_held_out(j: &JobResults) -> bool {
    j.record.held_out.episodes > 0
}

/// A seed succeeds when at least half of its held-out starts succeed
/// (`evaluation::success`: the time limit reached without a termination,
/// at `min_speed` or faster). Records without held-out starts fall back to
/// the nominal start (the rule before the protocol).
pub fn success(j: &JobResults) -> bool {
    if has_held_out(j) {
        return seed_succeeds(j.record.held_out.success_rate);
    }
    nominal_success(j)
}

/// The nominal start walks the whole episode without a fall at at least
/// the experiment's `evaluation.min_speed` (records older than the end
/// reasons have no `end`, so it is read from the fall and the length).
pub fn nominal_success(j: &JobResults) -> bool {
    let e = &j.record.evaluation;
    !e.fell && e.length >= j.episode_steps && e.speed >= j.min_speed
}

/// Learner steps of the first evaluation reaching 90 % of the run's best
/// evaluation return (None when the best is not positive).
pub fn steps_to_convergence(j: &JobResults) -> Option<f64> {
    let best = j
        .eval
        .iter()
        .map(|r| r.ret)
        .fold(f64::NEG_INFINITY, f64::max);
    if best <= 0.0 {
        return None;
    }
    j.eval
        .iter()
        .find(|r| r.ret >= 0.9 * best)
        .map(|r| r.learner_steps)
}

/// Whether every job of an arm has its held-out episodes' gaits (records
/// made before gaits were, and not rescored, have none).
pub(crate) fn gaits_scored(g: &[&JobResults]) -> bool {
    g.iter()
        .all(|j| j.record.held_out.trot_success_rate.is_some())
}

/// A seed trots when at least half of its held-out starts are trot
/// successes (`evaluation::trot_success`), as `success` for success.
pub fn trots(j: &JobResults) -> bool {
    has_held_out(j)
        && j.record
            .held_out
            .trot_success_rate
            .is_some_and(seed_succeeds)
}

/// Jobs made up for the readers' unit tests.
#[cfg(test)]
pub(crate) mod fixture {
    use super::{EpisodeRow, JobResults};
    use crate::experiment::evaluation::HeldOutSummary;
    use crate::experiment::job_dir::FinalRecord;
    use std::path::PathBuf;

    /// A job whose held-out episodes have these (success, roll std) pairs;
    /// the other angles are fixed multiples of the roll std.
    pub(crate) fn job(algorithm: &str, seed: u64, episodes: &[(bool, f64)]) -> JobResults {
        let succeeded = episodes.iter().filter(|e| e.0).count();
        JobResults {
            dir: PathBuf::new(),
            algorithm: algorithm.into(),
            seed,
            record: FinalRecord {
                algorithm: algorithm.into(),
                seed,
                learner_steps: 0,
                es_steps: 0,
                es_steps_reused: 0,
                critic_refit_steps: 0,
                held_out: HeldOutSummary {
                    episodes: episodes.len(),
                    success_rate: succeeded as f64 / episodes.len() as f64,
                    ..HeldOutSummary::default()
                },
                evaluation: Default::default(),
                provenance: None,
            },
            eval: Vec::new(),
            trajectory: Vec::new(),
            episodes: episodes
                .iter()
                .map(|&(success, r)| EpisodeRow {
                    success,
                    trot_success: None,
                    roll_std: r,
                    roll_max: 3.0 * r,
                    pitch_std: 0.5 * r,
                    pitch_max: 2.0 * r,
                })
                .collect(),
            wall_seconds: Some(60.0 * seed as f64),
            episode_steps: 600,
            min_speed: 0.5,
        }
    }
}
