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

/// A CSV: `header`, then one line per row.
fn csv<R>(header: &str, rows: &[R], line: impl Fn(&R) -> String) -> String {
    let mut out = format!("{header}\n");
    for r in rows {
        out.push_str(&line(r));
        out.push('\n');
    }
    out
}

/// Every ES iteration.
fn es_csv(state: &JobState) -> String {
    csv(
        "learner_steps,iteration,current,best_sample,mean_sample,adopted,sigma,env_steps,max_offset",
        &state.es_rows,
        |r| {
            format!(
                "{},{},{:.6},{:.6},{:.6},{},{:.6},{},{:.6}",
                r.learner_steps,
                r.iteration,
                r.current,
                r.best_sample,
                r.mean_sample,
                r.adopted,
                r.sigma,
                r.env_steps,
                r.max_offset
            )
        },
    )
}

/// Every critic refit.
fn refit_csv(state: &JobState) -> String {
    let opt = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v:.6}"));
    csv(
        "learner_steps,env_steps,first_value_loss,last_value_loss,ppo_value_loss_before,first_rollout_value_loss",
        &state.refit_rows,
        |r| {
            format!(
                "{},{},{:.6},{:.6},{},{}",
                r.learner_steps,
                r.env_steps,
                r.first_value_loss,
                r.last_value_loss,
                opt(r.ppo_value_loss_before),
                opt(r.first_rollout_value_loss)
            )
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::job_dir::{ES_LOG, EVAL, REFIT_LOG, TRAIN};
    use crate::experiment::records::{EsRow, RefitRow};

    fn state(es_rows: Vec<EsRow>, refit_rows: Vec<RefitRow>) -> JobState {
        JobState {
            boundary: 0,
            es_steps: 0,
            es_steps_reused: 0,
            next_eval: 0,
            next_es: 0,
            next_checkpoint: 0,
            ftg: None,
            es: None,
            eval_rows: Vec::new(),
            train_rows: Vec::new(),
            es_rows,
            events_bytes: 0,
            refit_rows,
        }
    }

    fn es_row(learner_steps: u64, adopted: bool) -> EsRow {
        EsRow {
            learner_steps,
            iteration: 0,
            current: 10.0,
            best_sample: 12.5,
            mean_sample: 9.0,
            adopted,
            sigma: 0.01,
            env_steps: 600,
            max_offset: 0.002,
        }
    }

    fn refit_row(learner_steps: u64, before: Option<f64>) -> RefitRow {
        RefitRow {
            learner_steps,
            env_steps: 16_384,
            first_value_loss: 0.061,
            last_value_loss: 0.032,
            ppo_value_loss_before: before,
            first_rollout_value_loss: before.map(|b| 2.0 * b),
        }
    }

    #[test]
    fn what_a_job_writes_the_results_reader_reads_back_row_by_row() {
        let dir = std::env::temp_dir().join(format!("gaitlab-logs-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        // A phase that moved the generator at 100 k, one that did not at
        // 150 k; the second refit predates the like-for-like pair.
        let s = state(
            vec![es_row(100_000, true), es_row(150_000, false)],
            vec![refit_row(100_000, Some(0.024)), refit_row(150_000, None)],
        );
        write_logs(&dir, &s, 0.5).unwrap();
        let moved = crate::results::es_phases::moved_phases(&dir.join(ES_LOG))
            .unwrap()
            .unwrap();
        assert_eq!(moved.into_iter().collect::<Vec<_>>(), vec![100_000]);
        let refits = crate::results::refits::job_refits(&dir).unwrap().unwrap();
        assert_eq!(refits.len(), 2);
        let (r0, r1) = (&refits[0], &refits[1]);
        assert_eq!((r0.learner_steps, r0.moved), (100_000, true));
        assert_eq!((r1.learner_steps, r1.moved), (150_000, false));
        assert!((r0.first - 0.061).abs() < 1e-9 && (r0.last - 0.032).abs() < 1e-9);
        assert!((r0.before - 0.024).abs() < 1e-9 && (r0.after - 0.048).abs() < 1e-9);
        // Not recorded is an empty field, read back as not a number.
        assert!(r1.before.is_nan() && r1.after.is_nan());
        // Every line has the header's fields, the empty ones included.
        for name in [ES_LOG, REFIT_LOG, EVAL, TRAIN] {
            let text = std::fs::read_to_string(dir.join(name)).unwrap();
            let fields: Vec<usize> = text.lines().map(|l| l.split(',').count()).collect();
            assert!(fields.iter().all(|f| *f == fields[0]), "{name}: {fields:?}");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
