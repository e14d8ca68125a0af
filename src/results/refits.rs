//! `tables/critic_refit.{md,csv}`: what the critic refits after ES phases
//! (`es_schedule.refit_critic`) measured, per job with a critic_refit.csv.
//! The staleness itself: PPO's value loss over its last update before the
//! phase (the old generator) against the refit's over its passes on its
//! first rollout (the new one), the same critic, policy and procedure. If
//! the generator's move leaves the critic with the old generator's
//! values, the second is the higher. Beside it the refit's first and last
//! pass (how far the refit brought it), and the split by whether the phase
//! moved the generator (es.csv's `adopted`; none did under the ES's
//! placebo): a phase that moved nothing is the control, its two losses
//! differing by the new rollout alone.

use std::path::Path;

use super::es_phases::moved_phases;
use super::job_results::Csv;
use super::stats;
use super::table::{Cell, Column, Table};
use crate::experiment::error::Result;
use crate::experiment::job_dir::{ES_LOG, FINAL, REFIT_LOG};

const PREAMBLE: &str = "# The critic refits after ES phases\n\n\
     From each job's critic_refit.csv (es_schedule.refit_critic: after every ES phase, rollouts \
     of the current policy under the new generator, each followed by PPO's value-only passes; \
     the policy and the learner steps untouched) and es.csv. Before: PPO's value loss over its \
     last update before the phase (`ppo/value_loss`: the mean over its passes on one rollout, \
     under the old generator). After: the refit's over its passes on its first rollout (the \
     same critic and policy, the new generator). First and last pass: the refit's value loss \
     over its first and its last value-only pass. Per seed the means over its refits, all of \
     them and those after a phase that moved nothing (no ES iteration adopted a sample, or \
     every phase of a job with the ES's placebo, `es_schedule.apply: false`: the control). \
     Over seeds: how many have After above Before, and the exact two-sided sign-flip test of \
     the mean of After - Before. Records of gaitlab-8a4bb45 have no Before \
     and After (empty cells, left out of the test).\n\n";

/// One refit: after the ES phase at `learner_steps`, the value losses,
/// and whether the phase moved the generator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RefitRow {
    pub learner_steps: u64,
    pub first: f64,
    pub last: f64,
    /// PPO's value loss over its last update before the phase (NaN when
    /// not recorded).
    pub before: f64,
    /// The refit's over its first rollout's passes (NaN when not recorded).
    pub after: f64,
    pub moved: bool,
}

/// A job's refits, or None when it has no critic_refit.csv (or no es.csv
/// with `adopted` to split them by).
pub fn job_refits(job: &Path) -> Result<Option<Vec<RefitRow>>> {
    let path = job.join(REFIT_LOG);
    if !path.is_file() {
        return Ok(None);
    }
    let Some(moved) = moved_phases(&job.join(ES_LOG))? else {
        return Ok(None);
    };
    let csv = Csv::read(&path, &[])?;
    let (s, f, l) = (
        csv.required("learner_steps")?,
        csv.required("first_value_loss")?,
        csv.required("last_value_loss")?,
    );
    let (b, a) = (
        csv.optional("ppo_value_loss_before"),
        csv.optional("first_rollout_value_loss"),
    );
    let rows = csv.typed(|at| {
        let maybe = |c: Option<usize>| c.map_or(f64::NAN, at);
        (at(s) as u64, at(f), at(l), maybe(b), maybe(a))
    })?;
    Ok(Some(
        rows.into_iter()
            .map(|(learner_steps, first, last, before, after)| RefitRow {
                learner_steps,
                first,
                last,
                before,
                after,
                moved: moved.contains(&learner_steps),
            })
            .collect(),
    ))
}

/// Means over `rows`: (before, after, first pass, last pass); NaN where
/// there is none.
fn means(rows: &[&RefitRow]) -> [f64; 4] {
    let m = |f: fn(&RefitRow) -> f64| {
        let v: Vec<f64> = rows
            .iter()
            .map(|r| f(r))
            .filter(|v| v.is_finite())
            .collect();
        if v.is_empty() {
            f64::NAN
        } else {
            stats::mean(&v)
        }
    };
    [
        m(|r| r.before),
        m(|r| r.after),
        m(|r| r.first),
        m(|r| r.last),
    ]
}

fn columns() -> Vec<Column> {
    vec![
        Column::text("algorithm", "arm"),
        Column::number("seed", "seed"),
        Column::number("refits", "refits"),
        Column::number("refits_unmoved", "after a phase that moved nothing"),
        Column::number("before", "Before"),
        Column::number("after", "After"),
        Column::number("first_pass", "first pass"),
        Column::number("last_pass", "last pass"),
        Column::number("unmoved_before", "Before, nothing moved"),
        Column::number("unmoved_after", "After, nothing moved"),
    ]
}

/// After - Before over a seed's refits of one kind (None: not recorded).
pub(crate) fn excess(rows: &[&RefitRow]) -> Option<f64> {
    let [before, after, ..] = means(rows);
    (before.is_finite() && after.is_finite()).then_some(after - before)
}

/// "k of n seeds (mean LABEL m; sign-flip p)": how many of the per-seed
/// differences `d` are positive, their mean, and the exact two-sided
/// sign-flip test over seeds.
pub(crate) fn over_seeds(d: &[f64], mean_label: &str) -> String {
    let test = super::cells::sign_flip_cell(d, "sign-flip p = ");
    let mean = if d.is_empty() {
        "-".to_string()
    } else {
        format!("{:.4}", stats::mean(d))
    };
    format!(
        "{} of {} seeds (mean {mean_label} {mean}; {test})",
        d.iter().filter(|x| **x > 0.0).count(),
        d.len()
    )
}

/// The test line over seeds' excesses.
fn test_line(what: &str, d: &[f64]) -> String {
    format!(
        "After above Before {what} in {}.",
        over_seeds(d, "After - Before")
    )
}

/// The tables of a run directory (None when no finished job has refits):
/// a row per seed; below the Markdown, the tests over seeds per arm.
pub fn tables(run_dir: &Path) -> Result<Option<(String, String)>> {
    let mut table = Table::new(columns());
    let mut summary = String::new();
    let mut arms: Vec<String> = crate::experiment::job_dir::finished_job_dirs(run_dir)?
        .iter()
        .filter_map(|j| Some(j.parent()?.file_name()?.to_string_lossy().to_string()))
        .collect();
    arms.dedup();
    for arm in arms {
        let (mut all, mut unmoved, mut seeds) = (Vec::new(), Vec::new(), 0);
        for seed in 1..=1000u64 {
            let job = run_dir.join(&arm).join(format!("seed{seed}"));
            if !job.join(FINAL).is_file() {
                continue;
            }
            let Some(rows) = job_refits(&job)? else {
                continue;
            };
            seeds += 1;
            let every: Vec<&RefitRow> = rows.iter().collect();
            let still: Vec<&RefitRow> = rows.iter().filter(|r| !r.moved).collect();
            let [b, a, f, l] = means(&every);
            let [ub, ua, ..] = means(&still);
            table.push(vec![
                Cell::text(arm.clone()),
                Cell::count(seed as usize),
                Cell::count(every.len()),
                Cell::count(still.len()),
                Cell::number(b, 4),
                Cell::number(a, 4),
                Cell::number(f, 4),
                Cell::number(l, 4),
                Cell::number(ub, 4),
                Cell::number(ua, 4),
            ]);
            all.extend(excess(&every));
            unmoved.extend(excess(&still));
        }
        if seeds == 0 {
            continue;
        }
        summary.push_str(&format!(
            "\n{arm}: {} {}\n",
            test_line("over all refits", &all),
            test_line("after phases that moved nothing", &unmoved)
        ));
    }
    if summary.is_empty() {
        return Ok(None);
    }
    Ok(Some((
        format!("{PREAMBLE}{}{summary}", table.markdown()),
        table.csv(),
    )))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refits_measure_the_staleness_against_the_phase_that_moved_nothing() {
        let dir = std::env::temp_dir().join(format!("gaitlab-refits-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        // Two seeds, phases at 100 (moved), 200 (nothing moved), 300
        // (moved); After above Before by 0.1 after a move, by 0 after none.
        for (seed, base) in [(1, 0.2), (2, 0.4)] {
            let job = dir.join(format!("eeppo/seed{seed}"));
            std::fs::create_dir_all(&job).unwrap();
            std::fs::write(job.join(FINAL), "{}").unwrap();
            std::fs::write(
                job.join(ES_LOG),
                "learner_steps,iteration,adopted\n100,0,true\n100,1,false\n200,0,false\n300,0,true\n",
            )
            .unwrap();
            let after = |moved: bool| base + if moved { 0.1 } else { 0.0 };
            std::fs::write(
                job.join(REFIT_LOG),
                format!(
                    "learner_steps,env_steps,first_value_loss,last_value_loss,ppo_value_loss_before,first_rollout_value_loss\n\
                     100,16,0.5,0.05,{base},{}\n200,16,0.5,0.05,{base},{}\n300,16,0.5,0.05,{base},{}\n",
                    after(true),
                    after(false),
                    after(true)
                ),
            )
            .unwrap();
        }
        let rows = job_refits(&dir.join("eeppo/seed1")).unwrap().unwrap();
        assert_eq!(
            rows.iter().map(|r| r.moved).collect::<Vec<_>>(),
            [true, false, true]
        );
        let (md, csv) = tables(&dir).unwrap().unwrap();
        let line: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
        assert_eq!(&line[..4], ["eeppo", "1", "3", "1"], "{csv}");
        let num = |k: usize| line[k].parse::<f64>().unwrap();
        assert!((num(5) - num(4) - 0.2 / 3.0).abs() < 1e-12, "{csv}");
        assert!((num(9) - num(8)).abs() < 1e-12, "{csv}");
        assert!(
            md.contains("After above Before over all refits in 2 of 2 seeds")
                && md.contains("after phases that moved nothing in 0 of 2 seeds"),
            "{md}"
        );
        // The ES's placebo (es_schedule.apply: false): its adopted samples
        // never reach PPO, so every phase is one that moved nothing.
        std::fs::write(
            dir.join("eeppo/seed2/job_config.json"),
            r#"{"es_schedule": {"apply": false, "refit_critic": 4}}"#,
        )
        .unwrap();
        let placebo = job_refits(&dir.join("eeppo/seed2")).unwrap().unwrap();
        assert!(placebo.iter().all(|r| !r.moved), "{placebo:?}");
        std::fs::write(
            dir.join("eeppo/seed2/job_config.json"),
            r#"{"es_schedule": {"refit_critic": 4}}"#,
        )
        .unwrap();
        let applied = job_refits(&dir.join("eeppo/seed2")).unwrap().unwrap();
        assert_eq!(applied.iter().filter(|r| r.moved).count(), 2);
        // An older record (no Before and After): a row, empty cells, no test.
        let old = dir.join("old/eeppo/seed1");
        std::fs::create_dir_all(&old).unwrap();
        std::fs::write(old.join(FINAL), "{}").unwrap();
        std::fs::copy(dir.join("eeppo/seed1").join(ES_LOG), old.join(ES_LOG)).unwrap();
        std::fs::write(
            old.join(REFIT_LOG),
            "learner_steps,env_steps,first_value_loss,last_value_loss\n100,16,0.5,0.05\n",
        )
        .unwrap();
        let (md, _) = tables(&dir.join("old")).unwrap().unwrap();
        assert!(
            md.contains("in 0 of 0 seeds (mean After - Before -; n = 0: no test)"),
            "{md}"
        );
        // A job without refits has no table.
        let plain = dir.join("plain/eeppo/seed1");
        std::fs::create_dir_all(&plain).unwrap();
        std::fs::write(plain.join(FINAL), "{}").unwrap();
        assert!(tables(&dir.join("plain")).unwrap().is_none());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
