//! The critic's staleness after a move against after none, across runs:
//! a run whose ES moves the generator set against its placebo (the same
//! jobs with `es_schedule.apply: false`), both refitting the critic after
//! every phase (`es_schedule.refit_critic`), paired by seed. Per phase the
//! excess is the refit's value loss over its first rollout (the new
//! generator) less PPO's over its last update before the phase (the old
//! one); the control's excess is what the procedure gives with nothing
//! moved. The first phase is a matched pair: to there the two jobs are
//! one, so PPO's loss before it is the same number on both sides.

use std::path::Path;

use super::row::label;
use super::RefitsComparison;
use crate::experiment::error::{ExperimentError, Result};
use crate::results::refits::{excess, job_refits, over_seeds, RefitRow};
use crate::results::table::{Cell, Column, Table};

fn columns() -> Vec<Column> {
    vec![
        Column::csv_only(&["question"]),
        Column::number("seed", "seed"),
        Column::number("first_phase_steps", "first phase at"),
        Column::number("before_moved", "Before, moved"),
        Column::number("before_unmoved", "Before, unmoved"),
        Column::number("after_moved", "After, moved"),
        Column::number("after_unmoved", "After, unmoved"),
        Column::number("excess_moved", "excess over all phases, moved"),
        Column::number("excess_unmoved", "unmoved"),
    ]
}

/// One seed's pair: the two jobs' first refits and their excesses over all
/// phases.
struct Pair {
    seed: u64,
    first_moved: RefitRow,
    first_unmoved: RefitRow,
    excess_moved: f64,
    excess_unmoved: f64,
}

/// The seeds both sides finished with recorded Before and After.
fn pairs(c: &RefitsComparison) -> Result<Vec<Pair>> {
    let (moved_dir, unmoved_dir) = (
        c.moved.run.join(&c.moved.arm),
        c.unmoved.run.join(&c.unmoved.arm),
    );
    let mut out = Vec::new();
    for seed in 1..=1000u64 {
        let (jm, ju) = (
            moved_dir.join(format!("seed{seed}")),
            unmoved_dir.join(format!("seed{seed}")),
        );
        let done = |j: &Path| j.join(crate::experiment::job_dir::FINAL).is_file();
        if !(done(&jm) && done(&ju)) {
            continue;
        }
        let (Some(rm), Some(ru)) = (job_refits(&jm)?, job_refits(&ju)?) else {
            continue;
        };
        let setting =
            |j: &Path| crate::experiment::guard::stored_setting(j, "/es_schedule/refit_critic");
        let (sm, su) = (setting(&jm)?, setting(&ju)?);
        if sm != su {
            return Err(ExperimentError::Invalid(format!(
                "{} and {}: the critic is refitted differently (es_schedule.refit_critic {} against {}); \
                 a staleness pair needs the same refit on both sides",
                jm.display(),
                ju.display(),
                sm.map_or("absent".into(), |v| v.to_string()),
                su.map_or("absent".into(), |v| v.to_string())
            )));
        }
        let (Some(fm), Some(fu)) = (rm.first(), ru.first()) else {
            continue;
        };
        let all = |rows: &[RefitRow]| excess(&rows.iter().collect::<Vec<_>>());
        let (Some(em), Some(eu)) = (all(&rm), all(&ru)) else {
            continue;
        };
        if fm.learner_steps != fu.learner_steps || !(fm.before.is_finite() && fu.before.is_finite())
        {
            continue;
        }
        out.push(Pair {
            seed,
            first_moved: *fm,
            first_unmoved: *fu,
            excess_moved: em,
            excess_unmoved: eu,
        });
    }
    Ok(out)
}

/// The section of the Markdown page, and its CSV.
pub(super) fn section(list: &[RefitsComparison]) -> Result<(String, String)> {
    let mut md = String::from(
        "\n## The critic's staleness after a move against after none\n\n\
         Each pair sets a run whose ES moves the generator against the same jobs with the ES's \
         placebo (`es_schedule.apply: false`: nothing moves), both refitting the critic after \
         every phase. Before: PPO's value loss over its last update before the phase; After: the \
         refit's over its first rollout after it (critic_refit.csv); excess: After - Before. At \
         the first phase the two jobs are one to there (Before the same number); after it they \
         part. Over seeds, the exact two-sided sign-flip test of the moved side's excess less the \
         unmoved side's, at the first phase and over all phases (means per seed).\n\n",
    );
    let mut csv = String::new();
    for c in list {
        let pairs = pairs(c)?;
        if pairs.is_empty() {
            return Err(ExperimentError::Invalid(format!(
                "{} against {}: no seed finished in both with recorded refits",
                label(&c.moved),
                label(&c.unmoved)
            )));
        }
        let mut table = Table::new(columns());
        for p in &pairs {
            let (m, u) = (&p.first_moved, &p.first_unmoved);
            let mut row = vec![
                Cell::csv_only(vec![c.question.clone()]),
                Cell::count(p.seed as usize),
                Cell::count(m.learner_steps as usize),
            ];
            for v in [
                m.before,
                u.before,
                m.after,
                u.after,
                p.excess_moved,
                p.excess_unmoved,
            ] {
                row.push(Cell::number(v, 4));
            }
            table.push(row);
        }
        let lines = table.csv();
        // One header over every question's rows.
        let skip = if csv.is_empty() { 0 } else { 1 };
        csv.extend(lines.lines().skip(skip).map(|l| format!("{l}\n")));
        md.push_str(&format!(
            "### {}\n\nMoved: {}; unmoved: {}.\n\n{}",
            c.question,
            label(&c.moved),
            label(&c.unmoved),
            table.markdown()
        ));
        let same = pairs
            .iter()
            .filter(|p| p.first_moved.before == p.first_unmoved.before)
            .count();
        let first: Vec<f64> = pairs
            .iter()
            .map(|p| {
                (p.first_moved.after - p.first_moved.before)
                    - (p.first_unmoved.after - p.first_unmoved.before)
            })
            .collect();
        let all: Vec<f64> = pairs
            .iter()
            .map(|p| p.excess_moved - p.excess_unmoved)
            .collect();
        md.push_str(&format!(
            "\nBefore the first phase the same on both sides in {same} of {n} seeds. The moved side's \
             excess above the unmoved side's at the first phase in {}; over all phases in {}.\n\n",
            over_seeds(&first, "difference"),
            over_seeds(&all, "difference"),
            n = pairs.len()
        ));
    }
    Ok((md, csv))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::results::verdicts::Side;

    /// A job with refits at 100 and 200 learner steps: (before, after) each.
    fn job(dir: &Path, refit: u32, rows: [(f64, f64); 2]) {
        std::fs::create_dir_all(dir).unwrap();
        std::fs::write(dir.join("final.json"), "{}").unwrap();
        std::fs::write(
            dir.join("job_config.json"),
            format!(r#"{{"es_schedule": {{"refit_critic": {refit}}}}}"#),
        )
        .unwrap();
        std::fs::write(
            dir.join("es.csv"),
            "learner_steps,iteration,adopted\n100,1,true\n200,1,true\n",
        )
        .unwrap();
        let mut csv = String::from(
            "learner_steps,env_steps,first_value_loss,last_value_loss,ppo_value_loss_before,first_rollout_value_loss\n",
        );
        for (k, (b, a)) in rows.iter().enumerate() {
            csv.push_str(&format!("{},16,0.5,0.05,{b},{a}\n", 100 * (k + 1)));
        }
        std::fs::write(dir.join("critic_refit.csv"), csv).unwrap();
    }

    #[test]
    fn a_move_staler_than_no_move_shows_seed_by_seed_and_a_different_refit_is_refused() {
        let d = std::env::temp_dir().join(format!("gaitlab-refit-pairs-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        // Five seeds: the same Before at the first phase; After 0.02 above
        // it when the generator moved, 0.01 below when it did not.
        for seed in 1..=5u64 {
            let b = 0.01 * seed as f64;
            job(
                &d.join(format!("moved/eeppo/seed{seed}")),
                4,
                [(b, b + 0.02), (b, b + 0.03)],
            );
            job(
                &d.join(format!("still/eeppo/seed{seed}")),
                4,
                [(b, b - 0.01), (0.5, 0.5)],
            );
        }
        let c = RefitsComparison {
            question: "q".into(),
            moved: Side {
                run: d.join("moved"),
                arm: "eeppo".into(),
            },
            unmoved: Side {
                run: d.join("still"),
                arm: "eeppo".into(),
            },
        };
        let (md, csv) = section(std::slice::from_ref(&c)).unwrap();
        assert_eq!(csv.lines().count(), 1 + 5, "{csv}");
        assert!(
            md.contains("the same on both sides in 5 of 5 seeds"),
            "{md}"
        );
        // 5 of 5 positive: the exact sign-flip p of 5 pairs is 2/32.
        assert!(
            md.contains(
                "at the first phase in 5 of 5 seeds (mean difference 0.0300; sign-flip p = 0.0625)"
            ),
            "{md}"
        );
        // Over all phases: moved 0.025, unmoved -0.005.
        assert!(
            md.contains("over all phases in 5 of 5 seeds (mean difference 0.0300;"),
            "{md}"
        );
        // A side refitting otherwise is no control.
        job(&d.join("still/eeppo/seed3"), 2, [(0.03, 0.02), (0.5, 0.5)]);
        let err = section(&[c]).unwrap_err().to_string();
        assert!(err.contains("refit_critic 4 against 2"), "{err}");
        let _ = std::fs::remove_dir_all(&d);
    }
}
