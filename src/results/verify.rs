//! `gaitlab verify DIR`: the integrity of a results tree. Every run
//! directory under DIR (each directory with an `experiment.yaml`) and every
//! job in it (`RUN_DIR/ALG/seedK`) is checked, reading only:
//! - the job is one its directory names: an arm gaitlab has, its final
//!   record's algorithm and seed those of the directory;
//! - its final policy (and an unfinished job's checkpoint) has a manifest,
//!   every file in it matches the manifest, and the policy is of the arm's
//!   learner;
//! - its stored settings (`job_config.json`) are the ones `experiment.yaml`
//!   gives the job now, in every key that decides its numbers, and the
//!   robot files it ran with (where it recorded their checksums) are the
//!   ones on disk.
//!
//! Jobs run before `job_config.json` existed (2026-12-16) or before robot
//! checksums (2026-12-18) are counted as such: what they did not record
//! cannot be checked. Anything else wrong makes the report inconsistent.

use std::path::{Path, PathBuf};

use crate::experiment::error::{ExperimentError, Result};
use crate::experiment::guard;
use crate::experiment::job_dir::{FinalRecord, JobDir, FINAL};
use crate::experiment::{Algorithm, ExperimentConfig};
use crate::rl::checkpoint;

/// What was found about one job.
#[derive(Debug, Clone, PartialEq)]
pub struct JobReport {
    pub dir: PathBuf,
    /// What is wrong (empty: consistent).
    pub problems: Vec<String>,
    /// What the job did not record and so could not be checked.
    pub unrecorded: Vec<&'static str>,
}

/// Every job of every run directory under `root`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Report {
    pub runs: usize,
    pub jobs: Vec<JobReport>,
}

impl Report {
    pub fn inconsistent(&self) -> usize {
        self.jobs.iter().filter(|j| !j.problems.is_empty()).count()
    }

    /// A summary line per count, and a line per problem.
    pub fn text(&self) -> String {
        let mut out = String::new();
        for j in &self.jobs {
            for p in &j.problems {
                out.push_str(&format!("INCONSISTENT {}: {p}\n", j.dir.display()));
            }
        }
        let count = |what: &str| {
            self.jobs
                .iter()
                .filter(|j| j.problems.is_empty() && j.unrecorded.contains(&what))
                .count()
        };
        let checked = self
            .jobs
            .iter()
            .filter(|j| j.problems.is_empty() && j.unrecorded.is_empty())
            .count();
        out.push_str(&format!(
            "{} run directories, {} jobs: {checked} fully checked, {} inconsistent; \
             not recorded (older jobs, checked in every other respect): settings in {}, \
             robot file checksums in {}\n",
            self.runs,
            self.jobs.len(),
            self.inconsistent(),
            count(UNRECORDED_SETTINGS),
            count(UNRECORDED_ROBOT_FILES),
        ));
        out
    }
}

const UNRECORDED_SETTINGS: &str = "settings (no job_config.json)";
const UNRECORDED_ROBOT_FILES: &str = "robot file checksums";

/// Checks every run directory under `root` (`root` itself included).
pub fn verify_tree(root: &Path) -> Result<Report> {
    let mut runs = Vec::new();
    find_runs(root, &mut runs)?;
    if runs.is_empty() {
        return Err(ExperimentError::Invalid(format!(
            "{}: no experiment.yaml in it or under it (give a results directory, RUN_DIR, or a \
             directory of them)",
            root.display()
        )));
    }
    let mut report = Report {
        runs: runs.len(),
        jobs: Vec::new(),
    };
    for run in runs {
        report.jobs.extend(verify_run(&run)?);
    }
    Ok(report)
}

fn sorted_dirs(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| ExperimentError::at(dir, e))?
        .filter_map(|e| e.ok())
        // Symlinked directories are not followed (a tree could loop).
        .filter(|e| e.file_type().is_ok_and(|t| t.is_dir()))
        .map(|e| e.path())
        .collect();
    v.sort();
    Ok(v)
}

fn find_runs(dir: &Path, out: &mut Vec<PathBuf>) -> Result<()> {
    if dir
        .join(crate::experiment::job_dir::EXPERIMENT_FILE)
        .is_file()
    {
        out.push(dir.to_path_buf());
        return Ok(());
    }
    for d in sorted_dirs(dir)? {
        find_runs(&d, out)?;
    }
    Ok(())
}

/// The jobs of one run directory.
pub fn verify_run(run: &Path) -> Result<Vec<JobReport>> {
    let exp_file = run.join(crate::experiment::job_dir::EXPERIMENT_FILE);
    let text = crate::io::read_yaml(&exp_file, "experiment file")?;
    let cfg: Option<ExperimentConfig> = serde_yaml_ng::from_str(&text).ok();
    let mut out = Vec::new();
    for arm_dir in sorted_dirs(run)? {
        let arm = arm_dir
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        if matches!(arm.as_str(), "tables" | "figures" | "report" | "renders") {
            continue;
        }
        for job_dir in sorted_dirs(&arm_dir)? {
            let seed_name = job_dir
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            if !seed_name.starts_with("seed") {
                continue;
            }
            out.push(verify_job(
                &job_dir,
                &arm,
                &seed_name,
                cfg.as_ref(),
                &exp_file,
            ));
        }
    }
    Ok(out)
}

fn verify_job(
    dir: &Path,
    arm: &str,
    seed_name: &str,
    cfg: Option<&ExperimentConfig>,
    exp_file: &Path,
) -> JobReport {
    let mut report = JobReport {
        dir: dir.to_path_buf(),
        problems: Vec::new(),
        unrecorded: Vec::new(),
    };
    let mut problem = |p: String| report.problems.push(p);
    let job = match JobDir::parse(dir) {
        Ok((_, job)) => job,
        Err(_) => {
            problem(format!(
                "not a job directory gaitlab writes (ALG/seedK with ALG an arm gaitlab has): {arm}/{seed_name}"
            ));
            return report;
        }
    };
    let (algorithm, seed) = (job.algorithm, job.seed);
    let final_path = dir.join(FINAL);
    if final_path.is_file() {
        match crate::io::read_record(&final_path)
            .map_err(|e| e.to_string())
            .and_then(|t| serde_json::from_str::<FinalRecord>(&t).map_err(|e| e.to_string()))
        {
            Ok(r) if r.algorithm == algorithm.name() && r.seed == seed => {}
            Ok(r) => problem(format!(
                "final.json is the record of {}/seed{}, not of this directory's job",
                r.algorithm, r.seed
            )),
            Err(e) => problem(format!("final.json: {e}")),
        }
        let policy = dir.join(crate::experiment::job_dir::POLICY);
        if policy.is_dir() {
            check_policy(&policy, algorithm, &mut problem);
        }
    } else {
        let ckpt = dir.join(crate::experiment::job_dir::CHECKPOINT);
        if ckpt.is_dir() {
            check_policy(&ckpt, algorithm, &mut problem);
        }
    }
    check_settings(&mut report, dir, job, cfg, exp_file);
    report
}

/// The settings the job stored (`job_config.json`) against the experiment
/// file's now: the same job, the same settings and robot files.
fn check_settings(
    report: &mut JobReport,
    dir: &Path,
    job: crate::experiment::Job,
    cfg: Option<&ExperimentConfig>,
    exp_file: &Path,
) {
    let (algorithm, seed) = (job.algorithm, job.seed);
    match guard::stored_config(dir) {
        Ok(None) => report.unrecorded.push(UNRECORDED_SETTINGS),
        Ok(Some(stored)) => {
            if stored.get(guard::ROBOT_FILES).is_none() {
                report.unrecorded.push(UNRECORDED_ROBOT_FILES);
            }
            let named = (stored.get("algorithm"), stored.get("seed"));
            if named.0.and_then(|a| a.as_str()) != Some(algorithm.name())
                || named.1.and_then(|s| s.as_u64()) != Some(seed)
            {
                report.problems.push(format!(
                    "job_config.json is of {:?}/seed{:?}, not of this directory's job",
                    named.0, named.1
                ));
            }
            match cfg {
                None => report.problems.push(format!(
                    "{} does not parse as an experiment file, so the stored settings cannot be compared",
                    exp_file.display()
                )),
                Some(cfg) => match guard::effective_config(cfg, job) {
                    Ok(now) => {
                        let changed = guard::relevant_changes(&stored, &now, job);
                        if !changed.is_empty() {
                            report.problems.push(format!(
                                "the job ran with other settings or robot files than {} and \
                                 the robot's files give now: {}",
                                exp_file.display(),
                                changed.join("; ")
                            ));
                        }
                    }
                    Err(e) => report.problems.push(e.to_string()),
                },
            }
        }
        Err(e) => report.problems.push(e.to_string()),
    }
}

fn check_policy(ckpt: &Path, algorithm: Algorithm, problem: &mut dyn FnMut(String)) {
    match checkpoint::verify(ckpt) {
        Ok(true) => {}
        Ok(false) => {
            problem(format!(
                "{} has no manifest.json (seal a final policy from before manifests with \
                 `gaitlab rescore`)",
                ckpt.display()
            ));
            return;
        }
        Err(e) => {
            problem(e.to_string());
            return;
        }
    }
    match checkpoint::learner_of(ckpt) {
        Ok(kind) if kind != algorithm.learner().kind => problem(format!(
            "{}: a {kind} policy in a {} job",
            ckpt.display(),
            algorithm.name()
        )),
        Ok(_) => {}
        Err(e) => problem(e.to_string()),
    }
}
