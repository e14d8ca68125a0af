//! What a job writes of the rows it keeps (records.rs): eval.csv,
//! eval_episodes.csv, train.csv, es.csv and critic_refit.csv, each
//! rewritten whole and atomically at every checkpoint and at the end, so a
//! resumed run never duplicates or loses a row. The trainer computes; this
//! file only presents.

use std::path::Path;

use super::error::{ExperimentError, Result};
use super::evaluation::{episodes_csv, EPISODES_HEADER};
use super::records::JobState;
use crate::env::EndReason;
use crate::io::write_atomic;

/// A log file of the job directory, written whole and atomically.
fn write_log(dir: &Path, name: &str, text: &str) -> Result<()> {
    let path = dir.join(name);
    write_atomic(&path, text.as_bytes()).map_err(|e| ExperimentError::at(&path, e))
}

/// The logs from the in-memory rows (rewritten whole, so a resumed run
/// never duplicates or loses a row).
pub(super) fn write_logs(dir: &Path, state: &JobState, min_speed: f64) -> Result<()> {
    use crate::experiment::job_dir::{ES_LOG, EVAL, EVAL_EPISODES, REFIT_LOG, TRAIN};
    write_log(dir, EVAL_EPISODES, &eval_episodes_csv(state, min_speed))?;
    write_log(dir, EVAL, &eval_csv(state))?;
    write_log(dir, TRAIN, &train_csv(state))?;
    if !state.es_rows.is_empty() {
        write_log(dir, ES_LOG, &es_csv(state))?;
    }
    if !state.refit_rows.is_empty() {
        write_log(dir, REFIT_LOG, &refit_csv(state))?;
    }
    Ok(())
}

/// Every periodic evaluation's held-out episodes, one row each.
fn eval_episodes_csv(state: &JobState, min_speed: f64) -> String {
    let mut episodes = format!("learner_steps,{EPISODES_HEADER}\n");
    for r in &state.eval_rows {
        for line in episodes_csv(&r.episodes, min_speed).lines().skip(1) {
            episodes.push_str(&format!("{},{line}\n", r.learner_steps));
        }
    }
    episodes
}

/// The periodic evaluations: held-out columns first (the primary metric),
/// then the nominal start's under their old names.
fn eval_csv(state: &JobState) -> String {
    let mut eval = String::from(
        "learner_steps,es_steps,total_env_steps,held_out_episodes,held_out_success_rate,held_out_trot_success_rate,held_out_return,held_out_length,held_out_speed,held_out_distance",
    );
    for r in EndReason::ALL.map(EndReason::name) {
        eval.push_str(&format!(",ends_{r}"));
    }
    eval.push_str(",return,length,fell,distance,speed,roll_std,roll_mean,roll_max,roll_min,pitch_std,pitch_mean,pitch_max,pitch_min\n");
    for r in &state.eval_rows {
        let (h, s) = (&r.held_out, &r.summary);
        eval.push_str(&format!(
            "{},{},{},{},{:.6},{},{:.6},{:.6},{:.6},{:.6}",
            r.learner_steps,
            r.es_steps,
            r.learner_steps + r.es_steps,
            h.episodes,
            h.success_rate,
            h.trot_success_rate
                .map_or(String::new(), |t| format!("{t:.6}")),
            h.mean_return,
            h.mean_length,
            h.mean_speed,
            h.mean_distance
        ));
        for reason in EndReason::ALL.map(EndReason::name) {
            eval.push_str(&format!(
                ",{}",
                h.end_reasons.get(reason).copied().unwrap_or(0)
            ));
        }
        eval.push_str(&format!(
            ",{:.6},{},{},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6}\n",
            s.episode_return,
            s.length,
            s.fell,
            s.distance,
            s.speed,
            s.roll_std,
            s.roll_mean,
            s.roll_max,
            s.roll_min,
            s.pitch_std,
            s.pitch_mean,
            s.pitch_max,
            s.pitch_min
        ));
    }
    eval
}

/// The training episodes' statistics between evaluations.
fn train_csv(state: &JobState) -> String {
    let mut train = String::from("learner_steps,es_steps,episodes,mean_return,mean_speed,falls");
    for r in EndReason::ALL.map(EndReason::name) {
        train.push_str(&format!(",ends_{r}"));
    }
    train.push('\n');
    for r in &state.train_rows {
        train.push_str(&format!(
            "{},{},{},{:.6},{:.6},{}",
            r.learner_steps, r.es_steps, r.episodes, r.mean_return, r.mean_speed, r.falls
        ));
        for reason in EndReason::ALL.map(EndReason::name) {
            train.push_str(&format!(",{}", r.ends.get(reason).copied().unwrap_or(0)));
        }
        train.push('\n');
    }
    train
}

/// Every ES iteration.
fn es_csv(state: &JobState) -> String {
    let mut es = String::from(
        "learner_steps,iteration,current,best_sample,mean_sample,adopted,sigma,env_steps,max_offset\n",
    );
    for r in &state.es_rows {
        es.push_str(&format!(
            "{},{},{:.6},{:.6},{:.6},{},{:.6},{},{:.6}\n",
            r.learner_steps,
            r.iteration,
            r.current,
            r.best_sample,
            r.mean_sample,
            r.adopted,
            r.sigma,
            r.env_steps,
            r.max_offset
        ));
    }
    es
}

/// Every critic refit.
fn refit_csv(state: &JobState) -> String {
    let mut csv = String::from(
        "learner_steps,env_steps,first_value_loss,last_value_loss,ppo_value_loss_before,first_rollout_value_loss\n",
    );
    let opt = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v:.6}"));
    for r in &state.refit_rows {
        csv.push_str(&format!(
            "{},{},{:.6},{:.6},{},{}\n",
            r.learner_steps,
            r.env_steps,
            r.first_value_loss,
            r.last_value_loss,
            opt(r.ppo_value_loss_before),
            opt(r.first_rollout_value_loss)
        ));
    }
    csv
}
