//! `tables/critic_refit.{md,csv}`: what the critic refits after ES phases
//! (`es_schedule.refit_critic`) measured, per job with a critic_refit.csv:
//! PPO's value loss over each refit's first value-only pass (the critic as
//! the phase left it, on rollouts under the new generator) and over its
//! last, split by whether the phase moved the generator (its es.csv's
//! `adopted`). If the critic is what the non-stationarity breaks, its loss
//! on the first pass is higher after a move than after a phase that moved
//! nothing. Observational: which phases move is the ES's choice, and the
//! later phases, where returns are larger, move less often.

use std::collections::BTreeSet;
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
     the policy and the learner steps untouched). First pass: PPO's value loss over the refit's \
     first value-only pass, the critic as the ES phase left it; last pass: over its last. Per \
     seed the means over its refits after a phase that moved the generator (an ES iteration \
     adopted a sample, es.csv) and after one that did not. Over seeds with both kinds: how \
     many have the higher first-pass loss after a move, and the exact two-sided sign-flip test \
     of the mean difference (after a move less after none). Observational: which phases move \
     is the ES's choice.\n\n";

/// One refit: after the ES phase at `learner_steps`, the value loss over
/// its first and last pass, and whether the phase moved the generator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RefitRow {
    pub learner_steps: u64,
    pub first: f64,
    pub last: f64,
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
    let rows = csv.typed(|at| (at(s) as u64, at(f), at(l)))?;
    Ok(Some(
        rows.into_iter()
            .map(|(learner_steps, first, last)| RefitRow {
                learner_steps,
                first,
                last,
                moved: moved.contains(&learner_steps),
            })
            .collect(),
    ))
}

/// Means over one kind of refit: how many, first pass, last pass.
fn kind(rows: &[RefitRow], moved: bool) -> Option<(usize, f64, f64)> {
    let of: Vec<&RefitRow> = rows.iter().filter(|r| r.moved == moved).collect();
    let mean = |f: fn(&RefitRow) -> f64| stats::mean(&of.iter().map(|r| f(r)).collect::<Vec<_>>());
    (!of.is_empty()).then(|| (of.len(), mean(|r| r.first), mean(|r| r.last)))
}

fn columns() -> Vec<Column> {
    let mut c = vec![
        Column::text("algorithm", "arm"),
        Column::number("seed", "seed"),
    ];
    for (csv, md) in [("moved", "after a move"), ("unmoved", "after none")] {
        c.push(Column::number(
            &format!("{csv}_refits"),
            &format!("refits {md}"),
        ));
        c.push(Column::number(
            &format!("{csv}_first_value_loss"),
            &format!("first pass, {md}"),
        ));
        c.push(Column::number(
            &format!("{csv}_last_value_loss"),
            &format!("last pass, {md}"),
        ));
    }
    c
}

fn cells(rows: &[RefitRow], moved: bool) -> [Cell; 3] {
    match kind(rows, moved) {
        Some((n, first, last)) => [
            Cell::count(n),
            Cell::number(first, 4),
            Cell::number(last, 4),
        ],
        None => [Cell::count(0), Cell::text(""), Cell::text("")],
    }
}

/// The tables of a run directory (None when no finished job has refits):
/// a row per seed; below the Markdown, the test over seeds per arm.
pub fn tables(run_dir: &Path) -> Result<Option<(String, String)>> {
    let mut table = Table::new(columns());
    let mut summary = String::new();
    let jobs = crate::experiment::job_dir::finished_job_dirs(run_dir)?;
    let arms: BTreeSet<String> = jobs
        .iter()
        .filter_map(|j| Some(j.parent()?.file_name()?.to_string_lossy().to_string()))
        .collect();
    let mut any = false;
    for arm in arms {
        let (mut diffs, mut seeds) = (Vec::new(), 0);
        for seed in 1..=1000u64 {
            let job = run_dir.join(&arm).join(format!("seed{seed}"));
            if !job.join(FINAL).is_file() {
                continue;
            }
            let Some(rows) = job_refits(&job)? else {
                continue;
            };
            seeds += 1;
            let [a, b, c] = cells(&rows, true);
            let [d, e, f] = cells(&rows, false);
            table.push(vec![
                Cell::text(arm.clone()),
                Cell::count(seed as usize),
                a,
                b,
                c,
                d,
                e,
                f,
            ]);
            if let (Some(m), Some(u)) = (kind(&rows, true), kind(&rows, false)) {
                diffs.push(m.1 - u.1);
            }
        }
        if seeds == 0 {
            continue;
        }
        any = true;
        let test = if diffs.len() < 2 {
            format!("n = {}: no test", diffs.len())
        } else {
            format!("sign-flip p = {:.4}", stats::sign_flip_test(&diffs))
        };
        summary.push_str(&format!(
            "\n{arm}: first-pass value loss higher after a move than after none in {} of {} seeds \
             with both kinds ({test}).\n",
            diffs.iter().filter(|d| **d > 0.0).count(),
            diffs.len()
        ));
    }
    if !any {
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
    fn refits_split_by_move_and_tested_over_seeds() {
        let dir = std::env::temp_dir().join(format!("gaitlab-refits-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        // Two seeds: after a move the first pass is higher in both.
        for (seed, loss) in [(1, [0.3, 0.1, 0.2]), (2, [0.5, 0.2, 0.4])] {
            let job = dir.join(format!("eeppo/seed{seed}"));
            std::fs::create_dir_all(&job).unwrap();
            std::fs::write(job.join(FINAL), "{}").unwrap();
            std::fs::write(
                job.join(ES_LOG),
                "learner_steps,iteration,adopted\n100,0,true\n100,1,false\n200,0,false\n300,0,true\n",
            )
            .unwrap();
            std::fs::write(
                job.join(REFIT_LOG),
                format!(
                    "learner_steps,env_steps,first_value_loss,last_value_loss\n\
                     100,16,{},0.05\n200,16,{},0.05\n300,16,{},0.05\n",
                    loss[0], loss[1], loss[2]
                ),
            )
            .unwrap();
        }
        let rows = job_refits(&dir.join("eeppo/seed1")).unwrap().unwrap();
        assert_eq!(
            rows.iter().map(|r| r.moved).collect::<Vec<_>>(),
            [true, false, true]
        );
        assert_eq!(kind(&rows, true), Some((2, 0.25, 0.05)));
        let (md, csv) = tables(&dir).unwrap().unwrap();
        assert!(
            csv.lines()
                .nth(1)
                .unwrap()
                .starts_with("eeppo,1,2,0.25,0.05,1,0.1,"),
            "{csv}"
        );
        assert!(
            md.contains("higher after a move than after none in 2 of 2 seeds with both kinds (sign-flip p = 0.5000)"),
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
