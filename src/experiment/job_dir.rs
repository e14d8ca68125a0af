//! The one place that knows a job's directory, `RUN_DIR/ALG/seedK`: the
//! names of the files in it, which of them the archive keeps, how a job
//! maps to its directory and back, and the final record that marks a job
//! done. The trainer writes these files, the archive copies them, and the
//! readers of `crate::results` read them; each names them from here.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::algorithm::Algorithm;
use super::error::{ExperimentError, Result};
use super::evaluation::{EvalSummary, HeldOutSummary};

/// The experiment's resolved settings, in its run directory.
pub const EXPERIMENT_FILE: &str = "experiment.yaml";
/// The final record; its presence marks the job done.
pub const FINAL: &str = "final.json";
/// Each held-out episode's reward terms (`evaluation::terms_csv`).
pub const FINAL_TERMS: &str = "final_terms.csv";
/// The first held-out episode's footfalls (`evaluation::footfalls_csv`).
pub const FOOTFALLS: &str = "final_footfalls.csv";
/// Each final held-out episode (`evaluation::episodes_csv`).
pub const FINAL_EPISODES: &str = "final_episodes.csv";
/// The final nominal-start episode, one row per control step.
pub const FINAL_TRAJECTORY: &str = "final_trajectory.csv";
/// The evaluations during training, one row each.
pub const EVAL: &str = "eval.csv";
/// Each held-out episode of every evaluation during training.
pub const EVAL_EPISODES: &str = "eval_episodes.csv";
/// The training iterations' statistics.
pub const TRAIN: &str = "train.csv";
/// Wall time per session's stretch of training.
pub const TIMING: &str = "timing.csv";
/// The ES's iterations.
pub const ES_LOG: &str = "es.csv";
/// The critic refits after ES phases (`es_schedule.refit_critic`).
pub const REFIT_LOG: &str = "critic_refit.csv";
/// The final generator.
pub const FTG: &str = "ftg.yaml";
/// The job's effective configuration (`guard`).
pub const JOB_CONFIG: &str = "job_config.json";
/// The training checkpoint of an unfinished job.
pub const CHECKPOINT: &str = "checkpoint";
/// The compact final policy (actor only) of a finished job.
pub const POLICY: &str = "final_policy";

/// The files of a finished job that the archive keeps (and [`POLICY`]).
pub const ARCHIVED: [&str; 13] = [
    FINAL,
    FOOTFALLS,
    JOB_CONFIG,
    EVAL,
    EVAL_EPISODES,
    TRAIN,
    TIMING,
    FINAL_EPISODES,
    FINAL_TERMS,
    FINAL_TRAJECTORY,
    FTG,
    ES_LOG,
    REFIT_LOG,
];

/// The final record of a finished job: its presence marks the job done.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct FinalRecord {
    pub algorithm: String,
    pub seed: u64,
    pub learner_steps: u64,
    pub es_steps: u64,
    /// ES transitions that joined PPO updates (eeppo_reuse; 0 otherwise).
    #[serde(default)]
    pub es_steps_reused: u64,
    /// Environment steps of the critic refits after ES phases
    /// (`es_schedule.refit_critic`; none otherwise, and not written).
    #[serde(default, skip_serializing_if = "crate::io::is_default")]
    pub critic_refit_steps: u64,
    /// The final held-out evaluation (the primary result).
    #[serde(default)]
    pub held_out: HeldOutSummary,
    /// The final nominal-start episode (secondary: Table 1, the figures).
    pub evaluation: EvalSummary,
    /// What made the record: gaitlab's version and commit, the binary, the
    /// host's CPU and the job's threads (records before 2026-12-18 have
    /// none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub provenance: Option<crate::provenance::Provenance>,
}

/// One algorithm on one seed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Job {
    pub algorithm: Algorithm,
    pub seed: u64,
}

impl Job {
    pub fn id(&self) -> String {
        format!("{}/seed{}", self.algorithm.name(), self.seed)
    }

    pub fn dir(&self, experiment_dir: &Path) -> PathBuf {
        JobDir::of(experiment_dir, *self).path().to_path_buf()
    }
}

/// A job's directory.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct JobDir {
    path: PathBuf,
}

impl JobDir {
    /// The directory of `job` in the run directory `run_dir`.
    pub fn of(run_dir: &Path, job: Job) -> Self {
        Self {
            path: run_dir
                .join(job.algorithm.name())
                .join(format!("seed{}", job.seed)),
        }
    }

    /// The job a directory's path names (`.../ALG/seedK`, ALG an arm
    /// gaitlab has), and that directory.
    pub fn parse(path: &Path) -> Result<(Self, Job)> {
        let name = |p: Option<&Path>| {
            p.and_then(Path::file_name)
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default()
        };
        let arm = name(path.parent());
        let seed = name(Some(path));
        let algorithm = Algorithm::named(&arm);
        let seed_number = seed
            .strip_prefix("seed")
            .and_then(|s| s.parse::<u64>().ok());
        match (algorithm, seed_number) {
            (Some(algorithm), Some(seed)) => Ok((
                Self {
                    path: path.to_path_buf(),
                },
                Job { algorithm, seed },
            )),
            _ => Err(ExperimentError::Invalid(format!(
                "{}: not a job directory (RUN_DIR/ALG/seedK, with ALG an arm gaitlab has)",
                path.display()
            ))),
        }
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// A file of the job (one of this module's names).
    pub fn file(&self, name: &str) -> PathBuf {
        self.path.join(name)
    }

    /// The run directory the job is in.
    pub fn run_dir(&self) -> PathBuf {
        self.path
            .parent()
            .and_then(Path::parent)
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."))
            .to_path_buf()
    }

    pub fn is_finished(&self) -> bool {
        self.file(FINAL).is_file()
    }

    /// The final record (an error naming the file if it is not one).
    pub fn final_record(&self) -> Result<FinalRecord> {
        let path = self.file(FINAL);
        let text = crate::io::read_record(&path).map_err(|e| ExperimentError::at(&path, e))?;
        serde_json::from_str(&text).map_err(|e| ExperimentError::file("final record", &path, e))
    }
}

/// The directories of every finished job under a run directory
/// (`RUN_DIR/ALG/seedK` with a final record), sorted by path. Unfinished
/// jobs are left out: they join the tables when they finish.
pub fn finished_job_dirs(run_dir: &Path) -> Result<Vec<PathBuf>> {
    let sorted = |d: &Path| -> Result<Vec<PathBuf>> {
        let mut v: Vec<PathBuf> = std::fs::read_dir(d)
            .map_err(|e| ExperimentError::file("results directory", d, e))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.is_dir())
            .collect();
        v.sort();
        Ok(v)
    };
    let mut out = Vec::new();
    for alg in sorted(run_dir)? {
        out.extend(
            sorted(&alg)?
                .into_iter()
                .filter(|job| job.join(FINAL).is_file()),
        );
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_job_and_its_directory_map_to_each_other() {
        let job = Job {
            algorithm: Algorithm::named("eeppo").unwrap(),
            seed: 7,
        };
        let dir = JobDir::of(Path::new("results/sweep"), job);
        assert_eq!(dir.path(), Path::new("results/sweep/eeppo/seed7"));
        let (back, parsed) = JobDir::parse(dir.path()).unwrap();
        assert_eq!((back.clone(), parsed), (dir, job));
        assert_eq!(back.run_dir(), Path::new("results/sweep"));
        assert_eq!(
            JobDir::parse(Path::new("eeppo/seed7")).unwrap().0.run_dir(),
            Path::new(".")
        );
        for bad in ["results/sweep/td3/seed1", "results/sweep/eeppo/s1", "seed1"] {
            let err = JobDir::parse(Path::new(bad)).unwrap_err().to_string();
            assert!(err.contains("not a job directory"), "{bad}: {err}");
        }
    }
}
