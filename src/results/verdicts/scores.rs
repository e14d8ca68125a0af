//! Each seed's held-out scores at the point a comparison reads: the final
//! evaluation, or the first evaluation at or after a learner-step count.

use super::Side;
use crate::experiment::error::{ExperimentError, Result};
use crate::experiment::job_dir::EVAL;
use crate::results::job_results::{load, JobResults};

/// One seed's held-out scores at the point compared.
#[derive(Debug, Clone, PartialEq)]
pub struct SeedScore {
    pub seed: u64,
    /// Share of the held-out starts that succeed.
    pub success: f64,
    /// Share that are trot successes (None: the record has no gaits).
    pub trot: Option<f64>,
    /// Mean held-out return (None: the record has none at this point).
    pub ret: Option<f64>,
    /// Learner steps of the evaluation read (None: the final one).
    pub steps: Option<f64>,
}

/// Each seed of a side's arm, read at the compared point.
pub(super) fn scores(side: &Side, at_steps: Option<u64>) -> Result<Vec<SeedScore>> {
    arm_jobs(side)?.iter().map(|j| score(j, at_steps)).collect()
}

/// The finished jobs of a side's arm; an error naming the run and the arms
/// it has when there is none.
pub(super) fn arm_jobs(side: &Side) -> Result<Vec<JobResults>> {
    let jobs = load(&side.run)?;
    let arms: Vec<String> = jobs.iter().map(|j| j.algorithm.clone()).collect();
    let arm: Vec<JobResults> = jobs
        .into_iter()
        .filter(|j| j.algorithm == side.arm)
        .collect();
    if arm.is_empty() {
        let mut arms = arms;
        arms.dedup();
        return Err(ExperimentError::Invalid(format!(
            "{}: no finished job of arm '{}' (arms there: {})",
            side.run.display(),
            side.arm,
            if arms.is_empty() {
                "none".to_string()
            } else {
                arms.join(", ")
            }
        )));
    }
    Ok(arm)
}

fn score(j: &JobResults, at_steps: Option<u64>) -> Result<SeedScore> {
    let Some(at) = at_steps else {
        let h = &j.record.held_out;
        return Ok(SeedScore {
            seed: j.seed,
            success: h.success_rate,
            trot: h.trot_success_rate,
            ret: Some(h.mean_return),
            steps: None,
        });
    };
    let path = j.dir.join(EVAL);
    let row = j
        .eval
        .iter()
        .find(|r| r.learner_steps >= at as f64)
        .ok_or_else(|| {
            ExperimentError::at(
                &path,
                format!("no evaluation at or after {at} learner steps (at_steps)"),
            )
        })?;
    let success = row.held_out_success_rate.ok_or_else(|| {
        ExperimentError::at(
            &path,
            "no held_out_success_rate column: a record older than the held-out protocol",
        )
    })?;
    Ok(SeedScore {
        seed: j.seed,
        success,
        trot: row.held_out_trot_success_rate,
        ret: row.held_out_return,
        steps: Some(row.learner_steps),
    })
}
