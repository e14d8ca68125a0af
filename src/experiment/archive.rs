//! The archive: where a finished job's compact results go to be committed
//! (`archive:` in an experiment file, e.g. `docs/results/sweep`), and where
//! the runner takes finished jobs from on a machine without `results/`.
//! Compact means what the tables, figures and re-evaluations read: the
//! final record, the evaluation and training logs, the FTG, and the
//! actor-only final policy; no checkpoints, no replay buffers.

use super::error::{ExperimentError, Result};
use std::path::Path;

use super::config::ExperimentConfig;
use super::job_dir::Job;
use super::job_dir::{ARCHIVED, FINAL, POLICY};
use super::records::JobState;

/// Copies the archived files of a job; its final policy is written in the
/// compact form whatever form it has (`num_envs` as the job's).
fn copy_job(from: &Path, to: &Path, num_envs: usize) -> Result<()> {
    let err = |p: &Path, e: std::io::Error| ExperimentError::at(p, e);
    std::fs::create_dir_all(to).map_err(|e| err(to, e))?;
    for f in ARCHIVED {
        let src = from.join(f);
        if src.is_file() {
            std::fs::copy(&src, to.join(f)).map_err(|e| err(&src, e))?;
        }
    }
    let policy = from.join(POLICY);
    if policy.is_dir() {
        let (learner, extra) = crate::rl::learner::load(&policy, num_envs)?;
        let state: JobState = serde_json::from_value(extra)
            .map_err(|e| ExperimentError::at(&policy, format!("job state: {e}")))?;
        let extra = serde_json::to_value(state.compact()).map_err(ExperimentError::internal)?;
        learner.save_policy(&to.join(POLICY), extra)?;
    }
    Ok(())
}

/// Copies `from` to `to` whole or not at all: into a temporary sibling,
/// then renamed over `to`.
fn copy_job_atomic(from: &Path, to: &Path, num_envs: usize) -> Result<()> {
    let tmp = crate::io::temporary_for(to).map_err(|e| ExperimentError::at(to, e))?;
    let _ = std::fs::remove_dir_all(&tmp);
    copy_job(from, &tmp, num_envs)?;
    if to.exists() {
        std::fs::remove_dir_all(to).map_err(|e| ExperimentError::at(to, e))?;
    }
    std::fs::rename(&tmp, to).map_err(|e| ExperimentError::at(to, e))
}

/// After a job finishes: its compact results into the archive (and the
/// experiment's resolved file beside them, for the tables). A job already
/// archived is left as it is unless `replace`.
pub fn store(cfg: &ExperimentConfig, job: Job, replace: bool) -> Result<()> {
    let Some(archive) = &cfg.archive else {
        return Ok(());
    };
    if !replace && job.dir(archive).join(FINAL).is_file() {
        return Ok(());
    }
    let from = job.dir(&cfg.experiment_dir());
    copy_job_atomic(&from, &job.dir(archive), cfg.num_envs)?;
    let resolved = cfg
        .experiment_dir()
        .join(crate::experiment::job_dir::EXPERIMENT_FILE);
    let text = std::fs::read(&resolved).map_err(|e| ExperimentError::at(&resolved, e))?;
    crate::io::write_atomic(
        &archive.join(crate::experiment::job_dir::EXPERIMENT_FILE),
        &text,
    )
    .map_err(|e| ExperimentError::at(archive, e))
}

/// Before a job runs: if the archive holds it finished, restore it into
/// the (locked) job directory and report true (the job is not rerun). The
/// files come first and final.json last, each renamed into place, so an
/// interrupted restore is redone.
pub fn restore(cfg: &ExperimentConfig, job: Job) -> Result<bool> {
    let Some(archive) = &cfg.archive else {
        return Ok(false);
    };
    let from = job.dir(archive);
    if !from.join(FINAL).is_file() {
        return Ok(false);
    }
    let to = job.dir(&cfg.experiment_dir());
    let copy = |src: &Path, dst: &Path| -> Result<()> {
        let bytes = std::fs::read(src).map_err(|e| ExperimentError::at(src, e))?;
        crate::io::write_atomic(dst, &bytes).map_err(|e| ExperimentError::at(dst, e))
    };
    use crate::rl::checkpoint::{MANIFEST, STATE, WEIGHTS};
    for name in [WEIGHTS, STATE, MANIFEST] {
        let (src, dst) = (from.join(POLICY).join(name), to.join(POLICY).join(name));
        if src.is_file() {
            copy(&src, &dst)?;
        } else if dst.is_file() {
            // Archived before manifests: no stale one may vouch for it.
            std::fs::remove_file(&dst).map_err(|e| ExperimentError::at(&dst, e))?;
        }
    }
    for f in ARCHIVED.iter().rev() {
        if from.join(f).is_file() {
            copy(&from.join(f), &to.join(f))?;
        }
    }
    Ok(true)
}
