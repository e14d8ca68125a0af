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

use super::cells::sign_flip_cell;
use std::collections::{BTreeMap, BTreeSet};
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

/// One PPO stretch after an ES phase: the change of the held-out mean
/// length over the stretch for the ES arm and for the fixed FTG over the
/// same steps, and whether the phase moved the generator (an iteration
/// adopted a sample; None: no es.csv to tell).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stretch {
    pub es_arm: f64,
    pub fixed: f64,
    pub moved: Option<bool>,
}

/// One seed's comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct SeedPhases {
    pub seed: u64,
    /// The PPO stretches after an ES phase compared.
    pub stretches: Vec<Stretch>,
    /// Across the first phase: ES arm, fixed FTG.
    pub first_es_arm: f64,
    pub first_fixed: f64,
}

impl SeedPhases {
    /// Mean change over the stretches: ES arm, fixed FTG.
    pub fn es_arm(&self) -> f64 {
        stats::mean(&self.stretches.iter().map(|s| s.es_arm).collect::<Vec<_>>())
    }

    pub fn fixed(&self) -> f64 {
        stats::mean(&self.stretches.iter().map(|s| s.fixed).collect::<Vec<_>>())
    }

    /// Over the stretches after a phase that moved the generator (or did
    /// not): how many, and the mean change of the ES arm and of the fixed
    /// FTG; None when there is none of that kind.
    pub fn after(&self, moved: bool) -> Option<(usize, f64, f64)> {
        let of: Vec<&Stretch> = self
            .stretches
            .iter()
            .filter(|s| s.moved == Some(moved))
            .collect();
        let mean =
            |f: fn(&Stretch) -> f64| stats::mean(&of.iter().map(|s| f(s)).collect::<Vec<_>>());
        (!of.is_empty()).then(|| (of.len(), mean(|s| s.es_arm), mean(|s| s.fixed)))
    }
}

/// The learner steps of the ES phases that moved the generator (an
/// iteration adopted a sample), from an es.csv; None when the job has no
/// es.csv or it has no `adopted` column (older records). A job with the
/// ES's placebo (`es_schedule.apply: false` in the job_config.json beside
/// it) adopts samples that PPO never gets: no phase moved its generator.
pub fn moved_phases(path: &Path) -> Result<Option<BTreeSet<u64>>> {
    if !path.is_file() {
        return Ok(None);
    }
    let csv = crate::results::job_results::Csv::read(path, &[])?;
    let Some(adopted) = csv.optional("adopted") else {
        return Ok(None);
    };
    let job = path.parent().unwrap_or(Path::new("."));
    let applied = crate::experiment::guard::stored_setting(job, "/es_schedule/apply")?;
    if applied.and_then(|a| a.as_bool()) == Some(false) {
        return Ok(Some(BTreeSet::new()));
    }
    let steps = csv.required("learner_steps")?;
    let rows = csv.typed(|at| (at(steps) as u64, at(adopted) == 1.0))?;
    Ok(Some(
        rows.into_iter()
            .filter(|(_, adopted)| *adopted)
            .map(|(steps, _)| steps)
            .collect(),
    ))
}

/// The comparison of one seed's two eval.csv; `moved`: the phases that
/// moved the generator, when known.
pub fn compare(
    es_arm: &[Row],
    fixed: &[Row],
    seed: u64,
    moved: Option<&BTreeSet<u64>>,
) -> Option<SeedPhases> {
    let at: BTreeMap<u64, f64> = fixed.iter().map(|r| (r.0, r.2)).collect();
    let delta_fixed = |a: u64, b: u64| Some(at.get(&b)? - at.get(&a)?);
    let mut stretches = Vec::new();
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
        stretches.push(Stretch {
            es_arm: next.2 - now.2,
            fixed: delta_fixed(now.0, next.0)?,
            moved: moved.map(|m| m.contains(&now.0)),
        });
    }
    let (first_es_arm, first_fixed) = first?;
    (!stretches.is_empty()).then_some(SeedPhases {
        seed,
        stretches,
        first_es_arm,
        first_fixed,
    })
}

const PREAMBLE: &str =
    "# Each ES phase against the same seed without ES: held-out episode length\n\n\
     From each job's eval.csv. After every ES phase (es_steps grew since the last evaluation) \
     that has a next evaluation with no ES phase between: the change of the held-out mean \
     episode length over that PPO stretch (50 k learner steps in the sweep), for the ES arm and \
     for the fixed-FTG seed over the same learner steps; per seed the mean over its stretches. \
     Seeds with the ES arm's change below the fixed FTG's, and the exact two-sided sign-flip \
     test of the mean difference over seeds (paired by seed). First phase: the change across \
     the first ES phase (the ES arm's last 50 k PPO steps before it and the phase) against the \
     fixed FTG's over the same steps. A description of the logs, not a causal test: the ES arm's \
     and the fixed FTG's policies differ after the first phase.\n\n";

/// The header of the table of every stretch.
pub const ALL_HEADER: &str = "| ES arm | against | seeds | stretches per seed | change after an ES phase, ES arm (mean over seeds) | fixed FTG | seeds with ES arm < fixed FTG | sign-flip p | first phase: ES arm | fixed FTG | seeds with ES arm > fixed FTG | sign-flip p |\n\
     |---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";

/// What the table that splits the stretches by whether the phase before
/// them moved the generator shows (a paragraph).
pub const MOVED_TEXT: &str =
    "The same stretches, split by whether the ES phase before them adopted a sample in any \
     iteration (its es.csv's `adopted`): the direct test of the non-stationarity suspect. If a \
     residual loses ground because its generator changed under it, the ES arm's change, less the \
     fixed FTG's over the same steps, is lower after a move than after a phase that left the \
     generator as it was. Per seed with both kinds: the mean of (ES arm - fixed FTG) after a \
     move less that after no move; seeds where it is negative, and the exact two-sided sign-flip \
     test over those seeds. Runs without es.csv (older records) are not split.\n\n";

/// The header of the table that splits the stretches by whether the phase
/// before them moved the generator.
pub const MOVED_HEADER: &str = "| ES arm | against | stretches after a move, after none (all seeds) | after a move: ES arm | fixed FTG | after none: ES arm | fixed FTG | seeds with both kinds | seeds losing more after a move | sign-flip p |\n\
     |---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";

/// `tables/es_phases.md` and `.csv` for every pair of arms `run_dir` has
/// (None when it has none).
pub fn tables(run_dir: &Path) -> Result<Option<(String, String)>> {
    let mut md = format!("{PREAMBLE}{ALL_HEADER}");
    let mut moved_md = format!(
        "\n## After a phase that moved the generator, and after one that did not\n\n{MOVED_TEXT}{MOVED_HEADER}"
    );
    let mut csv = String::from(CSV_HEADER);
    let mut any = false;
    for (arm, against) in PAIRS {
        let (a, b) = (run_dir.join(arm), run_dir.join(against));
        if !a.is_dir() || !b.is_dir() {
            continue;
        }
        let seeds = seeds_of(&a, &b)?;
        if seeds.is_empty() {
            continue;
        }
        any = true;
        csv.push_str(&csv_lines(arm, against, &seeds));
        md.push_str(&all_row(arm, against, &seeds));
        moved_md.push_str(&moved_row(arm, against, &seeds));
    }
    Ok(any.then(|| (md + &moved_md, csv)))
}

/// The CSV's header: a line per seed.
pub const CSV_HEADER: &str = "es_arm,against,seed,stretches,es_arm_change,fixed_change,first_es_arm,first_fixed,moved_stretches,moved_es_arm,moved_fixed,unmoved_stretches,unmoved_es_arm,unmoved_fixed\n";

/// A line per seed: the means over its stretches, and over those after a
/// move and after none (empty where there are none).
pub fn csv_lines(arm: &str, against: &str, seeds: &[SeedPhases]) -> String {
    let mut csv = String::new();
    for s in seeds {
        let kind = |moved: bool| match s.after(moved) {
            Some((n, e, f)) => format!("{n},{e:.4},{f:.4}"),
            None => ",,".to_string(),
        };
        let _ = writeln!(
            csv,
            "{arm},{against},{},{},{:.4},{:.4},{:.4},{:.4},{},{}",
            s.seed,
            s.stretches.len(),
            s.es_arm(),
            s.fixed(),
            s.first_es_arm,
            s.first_fixed,
            kind(true),
            kind(false)
        );
    }
    csv
}

/// The seeds both arm directories finished, compared (`compare`), with
/// the moves from the ES arm's es.csv where it has one.
pub fn seeds_of(es_arm: &Path, fixed: &Path) -> Result<Vec<SeedPhases>> {
    let mut seeds = Vec::new();
    for seed in 1..=1000u64 {
        let (ea, eb) = (
            es_arm.join(format!("seed{seed}/eval.csv")),
            fixed.join(format!("seed{seed}/eval.csv")),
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
        let moved = moved_phases(&ea.with_file_name(crate::experiment::job_dir::ES_LOG))?;
        if let Some(s) = compare(&ra, &rb, seed, moved.as_ref()) {
            seeds.push(s);
        }
    }
    Ok(seeds)
}

/// One pair's Markdown row over every stretch: means over seeds, the seeds
/// in the expected direction, and the exact sign-flip tests.
pub fn all_row(arm: &str, against: &str, seeds: &[SeedPhases]) -> String {
    let n = seeds.len();
    let diff: Vec<f64> = seeds.iter().map(|s| s.es_arm() - s.fixed()).collect();
    let first: Vec<f64> = seeds
        .iter()
        .map(|s| s.first_es_arm - s.first_fixed)
        .collect();
    let m = |f: &dyn Fn(&SeedPhases) -> f64| stats::mean(&seeds.iter().map(f).collect::<Vec<_>>());
    let stretches: Vec<String> = {
        let mut v: Vec<usize> = seeds.iter().map(|s| s.stretches.len()).collect();
        v.sort();
        v.dedup();
        v.iter().map(|x| x.to_string()).collect()
    };
    format!(
        "| {arm} | {against} | {n} | {} | {:.1} | {:.1} | {} of {n} | {} | {:.1} | {:.1} | {} of {n} | {} |\n",
        stretches.join(", "),
        m(&|s| s.es_arm()),
        m(&|s| s.fixed()),
        diff.iter().filter(|d| **d < 0.0).count(),
        sign_flip_cell(&diff, ""),
        m(&|s| s.first_es_arm),
        m(&|s| s.first_fixed),
        first.iter().filter(|d| **d > 0.0).count(),
        sign_flip_cell(&first, ""),
    )
}

/// One pair's Markdown row with the stretches split by whether the phase
/// before them moved the generator.
pub fn moved_row(arm: &str, against: &str, seeds: &[SeedPhases]) -> String {
    let all: Vec<&Stretch> = seeds.iter().flat_map(|s| &s.stretches).collect();
    if all.iter().any(|s| s.moved.is_none()) {
        return format!("| {arm} | {against} | not recorded (no es.csv) | | | | | | | |\n");
    }
    let kind = |moved: bool| -> (usize, String, String) {
        let of: Vec<&&Stretch> = all.iter().filter(|s| s.moved == Some(moved)).collect();
        let mean = |f: fn(&Stretch) -> f64| {
            if of.is_empty() {
                String::new()
            } else {
                format!(
                    "{:.1}",
                    stats::mean(&of.iter().map(|s| f(s)).collect::<Vec<_>>())
                )
            }
        };
        (of.len(), mean(|s| s.es_arm), mean(|s| s.fixed))
    };
    let ((nm, em, fm), (nu, eu, fu)) = (kind(true), kind(false));
    // Per seed with both kinds: (ES - fixed) after a move less after none.
    let d: Vec<f64> = seeds
        .iter()
        .filter_map(|s| {
            let ((_, em, fm), (_, eu, fu)) = (s.after(true)?, s.after(false)?);
            Some((em - fm) - (eu - fu))
        })
        .collect();
    let both = d.len();
    format!(
        "| {arm} | {against} | {nm}, {nu} | {em} | {fm} | {eu} | {fu} | {both} of {} | {} of {both} | {} |\n",
        seeds.len(),
        d.iter().filter(|x| **x < 0.0).count(),
        sign_flip_cell(&d, ""),
    )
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
        let s = compare(&es, &fixed, 3, None).unwrap();
        assert_eq!(s.stretches.len(), 2);
        assert_eq!(s.es_arm(), -100.0);
        assert_eq!(s.fixed(), 30.0);
        assert_eq!((s.first_es_arm, s.first_fixed), (260.0, 20.0));
        assert_eq!(s.after(true), None, "no es.csv: not split");
        // The phase at 100 moved the generator, the one at 200 did not.
        let moved: BTreeSet<u64> = [100].into();
        let s = compare(&es, &fixed, 3, Some(&moved)).unwrap();
        assert_eq!(s.after(true), Some((1, -100.0, 30.0)));
        assert_eq!(s.after(false), Some((1, -100.0, 30.0)));
        // No ES phase: nothing to compare.
        assert!(compare(&fixed, &fixed, 3, None).is_none());
    }
}
