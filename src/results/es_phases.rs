//! What each ES phase does to the held-out episodes, against the same seed
//! without an ES (`tables/es_phases.md|csv`): the test of the suspected
//! mechanism, on the logs alone.
//!
//! An ES arm (`eeppo`, `eeppo_reuse`) and the fixed-FTG arm (`ppo_fixed_ftg`)
//! share every setting and seed until the first ES phase. An ES phase ran
//! between two evaluations when `es_steps` grew between them. For every
//! such evaluation k of the ES arm (the generator just changed) with a next
//! evaluation k + 1 and no ES phase between them, the PPO stretch's change
//! of the held-out mean episode length, L[k + 1] - L[k], is set against the
//! fixed-FTG seed's over the same learner steps. Per seed: the mean over
//! its stretches of the difference; over seeds: how many are negative and
//! the exact two-sided sign-flip test of the mean. The first phase is
//! reported alone: L[k] - L[k - 1] across it (its 50 k PPO steps and the
//! ES phase) against the fixed FTG's over the same steps.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use crate::experiment::error::{ExperimentError, Result};
use crate::results::stats;

/// The ES arms and the arm each is set against.
pub const PAIRS: [(&str, &str); 2] = [("eeppo", "ppo_fixed_ftg"), ("eeppo_reuse", "ppo_fixed_ftg")];

/// One evaluation: learner steps, ES steps, held-out mean length.
type Row = (u64, u64, f64);

/// The rows of an eval.csv; None for records older than the held-out
/// protocol (no `held_out_length`).
fn rows(path: &Path) -> Result<Option<Vec<Row>>> {
    let text = crate::io::read_record(path).map_err(|e| ExperimentError::at(path, e))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .ok_or_else(|| ExperimentError::at(path, format!("no column {name}")))
    };
    if !header.contains(&"held_out_length") {
        return Ok(None);
    }
    let (s, e, l) = (
        col("learner_steps")?,
        col("es_steps")?,
        col("held_out_length")?,
    );
    lines
        .enumerate()
        .map(|(i, line)| {
            let cells: Vec<&str> = line.split(',').collect();
            let bad = || ExperimentError::at(path, format!("line {}", i + 2));
            let get = |c: usize| cells.get(c).copied().ok_or_else(bad);
            Ok((
                get(s)?.parse().map_err(|_| bad())?,
                get(e)?.parse().map_err(|_| bad())?,
                get(l)?.parse().map_err(|_| bad())?,
            ))
        })
        .collect::<Result<Vec<Row>>>()
        .map(Some)
}

/// One seed's comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct SeedPhases {
    pub seed: u64,
    /// PPO stretches after an ES phase compared.
    pub stretches: usize,
    /// Mean change of the held-out length over them: ES arm, fixed FTG.
    pub es_arm: f64,
    pub fixed: f64,
    /// Across the first phase: ES arm, fixed FTG.
    pub first_es_arm: f64,
    pub first_fixed: f64,
}

/// The comparison of one seed's two eval.csv.
pub fn compare(es_arm: &[Row], fixed: &[Row], seed: u64) -> Option<SeedPhases> {
    let at: BTreeMap<u64, f64> = fixed.iter().map(|r| (r.0, r.2)).collect();
    let delta_fixed = |a: u64, b: u64| Some(at.get(&b)? - at.get(&a)?);
    let (mut d_es, mut d_fixed) = (Vec::new(), Vec::new());
    let mut first = None;
    for k in 1..es_arm.len() {
        let (prev, now) = (es_arm[k - 1], es_arm[k]);
        if now.1 <= prev.1 {
            continue;
        }
        if first.is_none() {
            first = Some((now.2 - prev.2, delta_fixed(prev.0, now.0)?));
        }
        let Some(next) = es_arm.get(k + 1) else {
            continue;
        };
        if next.1 != now.1 {
            continue;
        }
        d_es.push(next.2 - now.2);
        d_fixed.push(delta_fixed(now.0, next.0)?);
    }
    let (first_es_arm, first_fixed) = first?;
    (!d_es.is_empty()).then(|| SeedPhases {
        seed,
        stretches: d_es.len(),
        es_arm: stats::mean(&d_es),
        fixed: stats::mean(&d_fixed),
        first_es_arm,
        first_fixed,
    })
}

/// `tables/es_phases.md` and `.csv` for every pair of arms `run_dir` has
/// (None when it has none).
pub fn tables(run_dir: &Path) -> Result<Option<(String, String)>> {
    let mut md = String::from(
        "# Each ES phase against the same seed without ES: held-out episode length\n\n\
         From each job's eval.csv. After every ES phase (es_steps grew since the last evaluation) \
         that has a next evaluation with no ES phase between: the change of the held-out mean \
         episode length over that PPO stretch (50 k learner steps in the sweep), for the ES arm and \
         for the fixed-FTG seed over the same learner steps; per seed the mean over its stretches. \
         Seeds with the ES arm's change below the fixed FTG's, and the exact two-sided sign-flip \
         test of the mean difference over seeds (paired by seed). First phase: the change across \
         the first ES phase (the ES arm's last 50 k PPO steps before it and the phase) against the \
         fixed FTG's over the same steps. A description of the logs, not a causal test: the ES arm's \
         and the fixed FTG's policies differ after the first phase.\n\n\
         | ES arm | against | seeds | stretches per seed | change after an ES phase, ES arm (mean over seeds) | fixed FTG | seeds with ES arm < fixed FTG | sign-flip p | first phase: ES arm | fixed FTG | seeds with ES arm > fixed FTG | sign-flip p |\n\
         |---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    let mut csv = String::from(
        "es_arm,against,seed,stretches,es_arm_change,fixed_change,first_es_arm,first_fixed\n",
    );
    let mut any = false;
    for (arm, against) in PAIRS {
        let Some(seeds) = pair_seeds(run_dir, arm, against, &mut csv)? else {
            continue;
        };
        if seeds.is_empty() {
            continue;
        }
        any = true;
        pair_row(&mut md, arm, against, &seeds);
    }
    Ok(any.then_some((md, csv)))
}

/// The seeds both arms finished, compared (`compare`), each also as a CSV
/// line; None when either arm's folder is missing.
fn pair_seeds(
    run_dir: &Path,
    arm: &str,
    against: &str,
    csv: &mut String,
) -> Result<Option<Vec<SeedPhases>>> {
    let mut seeds = Vec::new();
    let (a, b) = (run_dir.join(arm), run_dir.join(against));
    if !a.is_dir() || !b.is_dir() {
        return Ok(None);
    }
    for seed in 1..=1000u64 {
        let (ea, eb) = (
            a.join(format!("seed{seed}/eval.csv")),
            b.join(format!("seed{seed}/eval.csv")),
        );
        let finished = |p: &Path| {
            p.with_file_name(crate::experiment::job_dir::FINAL)
                .is_file()
        };
        if !(ea.is_file() && eb.is_file() && finished(&ea) && finished(&eb)) {
            continue;
        }
        let (Some(ra), Some(rb)) = (rows(&ea)?, rows(&eb)?) else {
            continue;
        };
        if let Some(s) = compare(&ra, &rb, seed) {
            let _ = writeln!(
                csv,
                "{arm},{against},{},{},{:.4},{:.4},{:.4},{:.4}",
                s.seed, s.stretches, s.es_arm, s.fixed, s.first_es_arm, s.first_fixed
            );
            seeds.push(s);
        }
    }
    Ok(Some(seeds))
}

/// One pair's Markdown row: means over seeds, the seeds in the expected
/// direction, and the exact sign-flip tests.
fn pair_row(md: &mut String, arm: &str, against: &str, seeds: &[SeedPhases]) {
    let n = seeds.len();
    let diff: Vec<f64> = seeds.iter().map(|s| s.es_arm - s.fixed).collect();
    let first: Vec<f64> = seeds
        .iter()
        .map(|s| s.first_es_arm - s.first_fixed)
        .collect();
    let m = |f: &dyn Fn(&SeedPhases) -> f64| stats::mean(&seeds.iter().map(f).collect::<Vec<_>>());
    let stretches: Vec<String> = {
        let mut v: Vec<usize> = seeds.iter().map(|s| s.stretches).collect();
        v.sort();
        v.dedup();
        v.iter().map(|x| x.to_string()).collect()
    };
    let p = |d: &[f64]| {
        if n < 2 {
            "n = 1: no test".to_string()
        } else {
            format!("{:.4}", stats::sign_flip_test(d))
        }
    };
    let _ = writeln!(
        md,
        "| {arm} | {against} | {n} | {} | {:.1} | {:.1} | {} of {n} | {} | {:.1} | {:.1} | {} of {n} | {} |",
        stretches.join(", "),
        m(&|s| s.es_arm),
        m(&|s| s.fixed),
        diff.iter().filter(|d| **d < 0.0).count(),
        p(&diff),
        m(&|s| s.first_es_arm),
        m(&|s| s.first_fixed),
        first.iter().filter(|d| **d > 0.0).count(),
        p(&first),
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_stretch_after_an_es_phase_is_set_against_the_same_steps() {
        // ES phases before the evaluations at 100 and 200 (es_steps grows).
        let es: Vec<Row> = vec![
            (50, 0, 40.0),
            (100, 10, 300.0),
            (150, 10, 200.0),
            (200, 20, 250.0),
            (250, 20, 150.0),
        ];
        let fixed: Vec<Row> = vec![
            (50, 0, 40.0),
            (100, 0, 60.0),
            (150, 0, 90.0),
            (200, 0, 100.0),
            (250, 0, 130.0),
        ];
        let s = compare(&es, &fixed, 3).unwrap();
        assert_eq!(s.stretches, 2);
        assert_eq!(s.es_arm, -100.0);
        assert_eq!(s.fixed, 30.0);
        assert_eq!((s.first_es_arm, s.first_fixed), (260.0, 20.0));
        // No ES phase: nothing to compare.
        assert!(compare(&fixed, &fixed, 3).is_none());
    }
}
