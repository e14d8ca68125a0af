//! `gaitlab compare FILE`: arms of different experiments tested against
//! each other (issue 26: a claim's verdict often sets one experiment's arm
//! against another's), each pair on one protocol: both runs' held-out
//! starts and success rule must be the same, and both sides are read at the
//! same point (the final evaluation, or the first evaluation at or after a
//! learner-step count). The tables go to `OUT.md` and `OUT.csv`; running it
//! twice gives identical files.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::cells::{p_cell, permutation_cell};
use super::job_results::{load, JobResults};
use super::stats;
use super::table::{Cell, Column, Table};
use crate::experiment::error::{ExperimentError, Result};
use crate::experiment::evaluation::{seed_succeeds, EvaluationConfig};
use crate::experiment::job_dir::{EVAL, EXPERIMENT_FILE};

/// A comparisons file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ComparisonsFile {
    /// The tables' path without extension: `OUT.md` and `OUT.csv`.
    pub out: PathBuf,
    pub comparisons: Vec<Comparison>,
    /// ES arms whose PPO stretches after each ES phase are set against a
    /// fixed-FTG arm's over the same steps (`es_phases`), across runs.
    #[serde(default)]
    pub phases: Vec<PhasesComparison>,
}

/// An ES arm's stretches after its ES phases against a fixed-FTG arm's
/// over the same learner steps, paired by seed.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhasesComparison {
    pub question: String,
    pub es: Side,
    pub fixed: Side,
}

/// One arm against another.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Comparison {
    /// What it asks (the table's first column).
    pub question: String,
    pub a: Side,
    pub b: Side,
    /// Read both sides at the first held-out evaluation at or after this
    /// many learner steps (eval.csv); absent: at the final one (final.json).
    #[serde(default)]
    pub at_steps: Option<u64>,
}

/// An arm of a run directory (an experiment's results or its archive).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Side {
    pub run: PathBuf,
    pub arm: String,
}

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

/// Reads a comparisons file; errors name the file and the field.
pub fn read(path: &Path) -> Result<ComparisonsFile> {
    let text = crate::io::read_yaml(path, "comparisons file")?;
    let file: ComparisonsFile = serde_yaml_ng::from_str(&text)
        .map_err(|e| ExperimentError::file("comparisons file", path, e))?;
    if file.comparisons.is_empty() {
        return Err(ExperimentError::file(
            "comparisons file",
            path,
            "comparisons: empty; nothing to compare",
        ));
    }
    Ok(file)
}

/// Writes the tables of every comparison in `file`; returns the files.
pub fn write(file: &ComparisonsFile) -> Result<Vec<PathBuf>> {
    let mut table = Table::new(columns());
    for c in &file.comparisons {
        same_protocol(&c.a.run, &c.b.run)?;
        let a = scores(&c.a, c.at_steps)?;
        let b = scores(&c.b, c.at_steps)?;
        table.push(row(c, &a, &b));
    }
    let mut md = format!("{}{}", preamble(), table.markdown());
    let mut outputs = vec![(file.out.with_extension("csv"), table.csv())];
    if !file.phases.is_empty() {
        let (phases_md, phases_csv) = phases(&file.phases)?;
        md.push_str(&phases_md);
        let stem = file.out.file_name().unwrap_or_default().to_string_lossy();
        outputs.push((
            file.out.with_file_name(format!("{stem}_phases.csv")),
            phases_csv,
        ));
    }
    outputs.insert(0, (file.out.with_extension("md"), md));
    let mut written = Vec::new();
    for (path, text) in outputs {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            crate::io::create_dir(dir).map_err(|e| ExperimentError::at(dir, e))?;
        }
        crate::io::write_atomic(&path, text.as_bytes())
            .map_err(|e| ExperimentError::at(&path, e))?;
        written.push(path);
    }
    Ok(written)
}

/// The phases section of the Markdown page, and its CSV (a line per seed).
fn phases(list: &[PhasesComparison]) -> Result<(String, String)> {
    use super::es_phases;
    let mut md = format!(
        "\n## Each ES phase against a fixed FTG of another run\n\n\
         As `tables/es_phases.md` within a run (the PPO stretch after each ES phase, the \
         held-out mean episode length's change, against the fixed-FTG seed's over the same \
         learner steps), here across runs, paired by seed. {}",
        es_phases::MOVED_TEXT
    );
    let mut csv = String::from(es_phases::CSV_HEADER);
    for c in list {
        same_protocol(&c.es.run, &c.fixed.run)?;
        let (es_dir, fixed_dir) = (c.es.run.join(&c.es.arm), c.fixed.run.join(&c.fixed.arm));
        let seeds = es_phases::seeds_of(&es_dir, &fixed_dir)?;
        if seeds.is_empty() {
            return Err(ExperimentError::Invalid(format!(
                "{} against {}: no seed finished in both with an ES phase and a stretch after it",
                es_dir.display(),
                fixed_dir.display()
            )));
        }
        let (a, b) = (label(&c.es), label(&c.fixed));
        csv.push_str(&es_phases::csv_lines(
            &c.es.run.join(&c.es.arm).display().to_string(),
            &c.fixed.run.join(&c.fixed.arm).display().to_string(),
            &seeds,
        ));
        md.push_str(&format!(
            "### {}\n\n{}{}\n{}{}\n",
            c.question,
            es_phases::ALL_HEADER,
            es_phases::all_row(&a, &b, &seeds),
            es_phases::MOVED_HEADER,
            es_phases::moved_row(&a, &b, &seeds)
        ));
    }
    Ok((md, csv))
}

fn preamble() -> String {
    "# Arms of different experiments, each pair on one protocol\n\n\
     Written by `gaitlab compare` from the committed run directories named in each row. Both \
     runs of a row evaluate the same held-out starts under the same success rule (their \
     `evaluation` sections are equal, or the row is refused), and both sides are read at the \
     same point: the final held-out evaluation (final.json), or the first evaluation at or after \
     the learner steps in the \"at\" column (eval.csv; the steps each side read are shown). A \
     seed walks (trots) when at least half of its held-out starts are successes (trot \
     successes). Intervals: Wilson's 95 % for the share of seeds. Tests, all two-sided: Fisher's \
     exact test on seeds walking and on seeds trotting; the permutation test on the difference \
     of mean success probability over seeds and of mean held-out return, exact (every split \
     enumerated) up to 10^6 splits, else marked (MC); when both sides ran the same seeds, the \
     exact sign-flip test on the per-seed differences of success probability (paired: the same \
     seed's first 100 k steps are often identical across arms). P(A > B): the probability of \
     improvement on the per-seed success probability. An arm of one seed is an observation: no \
     interval, no test.\n\n"
        .to_string()
}

/// An error naming both files and the first field that differs, unless
/// the two runs' held-out protocols are the same.
fn same_protocol(a: &Path, b: &Path) -> Result<()> {
    let (pa, pb) = (a.join(EXPERIMENT_FILE), b.join(EXPERIMENT_FILE));
    let (ea, eb) = (evaluation_of(&pa)?, evaluation_of(&pb)?);
    if let Some(field) = first_difference(&ea, &eb) {
        return Err(ExperimentError::Invalid(format!(
            "{} and {}: evaluation.{field} differs, so the two runs were not evaluated on one \
             protocol and cannot be compared",
            pa.display(),
            pb.display()
        )));
    }
    Ok(())
}

/// A run's `evaluation` section (the default where the file has none).
fn evaluation_of(path: &Path) -> Result<EvaluationConfig> {
    let text = crate::io::read_yaml(path, "experiment file")?;
    let value: serde_yaml_ng::Value = serde_yaml_ng::from_str(&text)
        .map_err(|e| ExperimentError::file("experiment file", path, e))?;
    match value.get("evaluation") {
        None => Ok(EvaluationConfig::default()),
        Some(v) => serde_yaml_ng::from_value(v.clone()).map_err(|e| {
            ExperimentError::file("experiment file", path, format!("evaluation: {e}"))
        }),
    }
}

/// The first field (dotted) where two protocols differ.
fn first_difference(a: &EvaluationConfig, b: &EvaluationConfig) -> Option<String> {
    let (va, vb) = (
        serde_yaml_ng::to_value(a).ok()?,
        serde_yaml_ng::to_value(b).ok()?,
    );
    fn walk(a: &serde_yaml_ng::Value, b: &serde_yaml_ng::Value, at: &str) -> Option<String> {
        match (a.as_mapping(), b.as_mapping()) {
            (Some(ma), Some(mb)) => ma.iter().find_map(|(k, x)| {
                let key = format!("{at}{}", k.as_str().unwrap_or("?"));
                match mb.get(k) {
                    Some(y) => walk(x, y, &format!("{key}.")),
                    None => Some(key),
                }
            }),
            _ => (a != b).then(|| at.trim_end_matches('.').to_string()),
        }
    }
    walk(&va, &vb, "")
}

/// Each seed of a side's arm, read at the compared point.
fn scores(side: &Side, at_steps: Option<u64>) -> Result<Vec<SeedScore>> {
    let jobs = load(&side.run)?;
    let arm: Vec<&JobResults> = jobs.iter().filter(|j| j.algorithm == side.arm).collect();
    if arm.is_empty() {
        let mut arms: Vec<&str> = jobs.iter().map(|j| j.algorithm.as_str()).collect();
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
    arm.iter().map(|j| score(j, at_steps)).collect()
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

fn columns() -> Vec<Column> {
    vec![
        Column::text("question", "question"),
        Column::text("a", "A"),
        Column::text("b", "B"),
        Column::text("at", "at"),
        Column::split(
            &["a_walks", "a_n", "a_walk_low", "a_walk_high"],
            "A: seeds walk [95 % CI]",
            false,
        ),
        Column::split(
            &["b_walks", "b_n", "b_walk_low", "b_walk_high"],
            "B: seeds walk [95 % CI]",
            false,
        ),
        Column::number("fisher_walk", "Fisher p, walk"),
        Column::split(&["a_trots", "b_trots"], "seeds trot, A against B", false),
        Column::number("fisher_trot", "Fisher p, trot"),
        Column::split(
            &["a_success_mean", "b_success_mean"],
            "success probability, mean, A against B",
            false,
        ),
        Column::text("permutation_success", "permutation p, success"),
        Column::text("sign_flip_success", "paired sign-flip p, success"),
        Column::text("permutation_return", "permutation p, held-out return"),
        Column::number("p_a_over_b", "P(A > B), success"),
    ]
}

/// A side's label: its arm and run directory.
fn label(side: &Side) -> String {
    format!("`{}` of `{}`", side.arm, side.run.display())
}

/// Where both sides were read: "final", or the learner steps each read.
fn at_cell(a: &[SeedScore], b: &[SeedScore]) -> String {
    let steps = |s: &[SeedScore]| {
        let mut v: Vec<String> = s
            .iter()
            .filter_map(|x| x.steps)
            .map(|x| format!("{x:.0}"))
            .collect();
        v.dedup();
        v.join("/")
    };
    match (steps(a), steps(b)) {
        (sa, sb) if sa.is_empty() && sb.is_empty() => "final".to_string(),
        (sa, sb) if sa == sb => format!("{sa} learner steps"),
        (sa, sb) => format!("{sa} (A), {sb} (B) learner steps"),
    }
}

/// Seeds at or above half: a count, with Wilson's interval when n > 1.
fn seeds_cell(k: usize, n: usize) -> Cell {
    let (lo, hi) = stats::wilson(k, n, 1.96);
    let text = if n == 1 {
        format!("{k} of 1 (n = 1: no interval)")
    } else {
        format!("{k} of {n} [{lo:.2}, {hi:.2}]")
    };
    Cell::split(
        vec![
            k.to_string(),
            n.to_string(),
            format!("{lo:.6}"),
            format!("{hi:.6}"),
        ],
        text,
    )
}

/// The two sides of a comparison, and whether they can be tested (more
/// than one seed each).
struct Pair<'a> {
    a: &'a [SeedScore],
    b: &'a [SeedScore],
}

impl Pair<'_> {
    fn tested(&self) -> bool {
        self.a.len() > 1 && self.b.len() > 1
    }

    fn no_test(&self) -> Cell {
        Cell::both(
            "",
            format!("n = {} against n = {}: no test", self.a.len(), self.b.len()),
        )
    }

    /// A p-value's cell, or why there is none.
    fn test(&self, p: f64) -> Cell {
        if self.tested() {
            Cell::both(format!("{p}"), p_cell(p))
        } else {
            self.no_test()
        }
    }

    fn permutation(&self, x: &[f64], y: &[f64]) -> Cell {
        if self.tested() {
            let text = permutation_cell(x, y);
            Cell::both(text.clone(), text)
        } else {
            self.no_test()
        }
    }

    /// Seeds trotting on each side and Fisher's test, when both are scored.
    fn trot_cells(&self) -> (Cell, Cell) {
        let trots = |s: &[SeedScore]| -> Option<usize> {
            s.iter()
                .map(|x| x.trot.map(seed_succeeds))
                .collect::<Option<Vec<bool>>>()
                .map(|v| v.into_iter().filter(|t| *t).count())
        };
        let (na, nb) = (self.a.len(), self.b.len());
        match (trots(self.a), trots(self.b)) {
            (Some(x), Some(y)) => (
                Cell::split(
                    vec![x.to_string(), y.to_string()],
                    format!("{x} of {na} against {y} of {nb}"),
                ),
                self.test(stats::fisher_exact(x, na, y, nb)),
            ),
            _ => (
                Cell::split(vec![String::new(); 2], "not scored"),
                Cell::both("", "not scored"),
            ),
        }
    }

    /// The exact sign-flip test on the per-seed differences of success,
    /// when both sides ran the same seeds.
    fn paired(&self) -> Cell {
        let seeds = |s: &[SeedScore]| {
            let mut v: Vec<u64> = s.iter().map(|x| x.seed).collect();
            v.sort_unstable();
            v
        };
        if !self.tested() {
            return self.no_test();
        }
        if seeds(self.a) != seeds(self.b) {
            return Cell::both("", "seeds differ: unpaired only");
        }
        let d: Vec<f64> = self
            .a
            .iter()
            .filter_map(|x| {
                let y = self.b.iter().find(|y| y.seed == x.seed)?;
                Some(x.success - y.success)
            })
            .collect();
        let p = stats::sign_flip_test(&d);
        Cell::both(format!("{p}"), p_cell(p))
    }
}

/// The row of one comparison: each side's seeds walking and trotting, and
/// the tests between them.
pub fn row(c: &Comparison, a: &[SeedScore], b: &[SeedScore]) -> Vec<Cell> {
    let pair = Pair { a, b };
    let walks = |s: &[SeedScore]| s.iter().filter(|x| seed_succeeds(x.success)).count();
    let success = |s: &[SeedScore]| s.iter().map(|x| x.success).collect::<Vec<f64>>();
    let returns = |s: &[SeedScore]| s.iter().map(|x| x.ret).collect::<Option<Vec<f64>>>();
    let (na, nb) = (a.len(), b.len());
    let (sa, sb) = (success(a), success(b));
    let (trot_text, fisher_trot) = pair.trot_cells();
    let return_test = match (returns(a), returns(b)) {
        (Some(x), Some(y)) => pair.permutation(&x, &y),
        _ => Cell::both("", "not recorded"),
    };
    let (ma, mb) = (stats::mean(&sa), stats::mean(&sb));
    vec![
        Cell::text(c.question.clone()),
        Cell::text(label(&c.a)),
        Cell::text(label(&c.b)),
        Cell::text(at_cell(a, b)),
        seeds_cell(walks(a), na),
        seeds_cell(walks(b), nb),
        pair.test(stats::fisher_exact(walks(a), na, walks(b), nb)),
        trot_text,
        fisher_trot,
        Cell::split(
            vec![format!("{ma:.6}"), format!("{mb:.6}")],
            format!("{ma:.3} against {mb:.3}"),
        ),
        pair.permutation(&sa, &sb),
        pair.paired(),
        return_test,
        if pair.tested() {
            Cell::number(stats::probability_of_improvement(&sa, &sb), 3)
        } else {
            pair.no_test()
        },
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn side(arm: &str) -> Side {
        Side {
            run: PathBuf::from("run"),
            arm: arm.into(),
        }
    }

    fn comparison() -> Comparison {
        Comparison {
            question: "q".into(),
            a: side("a"),
            b: side("b"),
            at_steps: None,
        }
    }

    fn seeds(seeds: &[u64], success: &[f64]) -> Vec<SeedScore> {
        seeds
            .iter()
            .zip(success)
            .map(|(&seed, &success)| SeedScore {
                seed,
                success,
                trot: Some(success / 2.0),
                ret: Some(100.0 * success),
                steps: None,
            })
            .collect()
    }

    /// The Markdown text of a row's cells, by column header.
    fn cells(row: Vec<Cell>) -> std::collections::BTreeMap<String, String> {
        columns()
            .into_iter()
            .zip(row)
            .map(|(c, cell)| (c.header.unwrap(), cell.markdown.unwrap()))
            .collect()
    }

    #[test]
    fn the_same_seeds_are_also_tested_paired_and_different_ones_are_not() {
        let ten: Vec<u64> = (1..=10).collect();
        let a = seeds(&ten, &[1.0; 10]);
        let b = seeds(&ten, &[0.0; 10]);
        let same = cells(row(&comparison(), &a, &b));
        // Every seed of A above its B: 2 of the 2^10 sign assignments are
        // as extreme.
        assert_eq!(same["paired sign-flip p, success"], p_cell(2.0 / 1024.0));
        assert_eq!(same["A: seeds walk [95 % CI]"], "10 of 10 [0.72, 1.00]");
        assert_eq!(same["B: seeds walk [95 % CI]"], "0 of 10 [0.00, 0.28]");
        assert_eq!(
            same["Fisher p, walk"],
            p_cell(stats::fisher_exact(10, 10, 0, 10))
        );
        // Success 1.0 trots at 0.5 (a seed trots at half), 0.0 does not.
        assert_eq!(same["seeds trot, A against B"], "10 of 10 against 0 of 10");
        let other: Vec<u64> = (11..=20).collect();
        let b = seeds(&other, &[0.0; 10]);
        let differ = cells(row(&comparison(), &a, &b));
        assert_eq!(
            differ["paired sign-flip p, success"],
            "seeds differ: unpaired only"
        );
        assert_eq!(differ["Fisher p, walk"], same["Fisher p, walk"]);
    }

    #[test]
    fn an_arm_of_one_seed_is_an_observation_with_no_interval_and_no_test() {
        let a = seeds(&[1], &[1.0]);
        let b = seeds(&[1, 2, 3], &[0.0, 1.0, 0.0]);
        let r = cells(row(&comparison(), &a, &b));
        assert_eq!(r["A: seeds walk [95 % CI]"], "1 of 1 (n = 1: no interval)");
        for test in [
            "Fisher p, walk",
            "Fisher p, trot",
            "permutation p, success",
            "paired sign-flip p, success",
            "P(A > B), success",
        ] {
            assert_eq!(r[test], "n = 1 against n = 3: no test", "{test}");
        }
    }

    #[test]
    fn records_without_gaits_are_not_scored_for_trot() {
        let mut a = seeds(&[1, 2], &[1.0, 1.0]);
        a[1].trot = None;
        let b = seeds(&[1, 2], &[0.0, 0.0]);
        let r = cells(row(&comparison(), &a, &b));
        assert_eq!(r["seeds trot, A against B"], "not scored");
        assert_eq!(r["Fisher p, trot"], "not scored");
    }

    #[test]
    fn a_comparisons_file_with_a_misspelt_field_is_refused_naming_file_and_field() {
        let dir =
            std::env::temp_dir().join(format!("gaitlab-verdicts-file-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("verdicts.yaml");
        std::fs::write(
            &path,
            "out: x\ncomparisons:\n  - question: q\n    a: {run: r, arm: eeppo}\n    \
             b: {run: r, arm: ppo}\n    at_step: 950000\n",
        )
        .unwrap();
        let err = read(&path).unwrap_err().to_string();
        assert!(err.contains(&path.display().to_string()), "{err}");
        assert!(err.contains("at_step"), "{err}");
        std::fs::write(&path, "out: x\ncomparisons: []\n").unwrap();
        let err = read(&path).unwrap_err().to_string();
        assert!(err.contains("comparisons: empty"), "{err}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn two_runs_on_different_held_out_starts_are_refused_naming_the_field() {
        let dir = std::env::temp_dir().join(format!("gaitlab-verdicts-{}", std::process::id()));
        let (a, b) = (dir.join("a"), dir.join("b"));
        for (d, seed) in [(&a, 0), (&b, 7)] {
            std::fs::create_dir_all(d).unwrap();
            std::fs::write(
                d.join(EXPERIMENT_FILE),
                format!("name: x\nevaluation:\n  episodes: 20\n  seed: {seed}\n"),
            )
            .unwrap();
        }
        assert!(same_protocol(&a, &a).is_ok());
        let err = same_protocol(&a, &b).unwrap_err().to_string();
        assert!(err.contains("evaluation.seed differs"), "{err}");
        assert!(
            err.contains(&a.join(EXPERIMENT_FILE).display().to_string()),
            "{err}"
        );
        std::fs::write(
            b.join(EXPERIMENT_FILE),
            "name: x\nevaluation:\n  start:\n    yaw: 0.3\n",
        )
        .unwrap();
        let err = same_protocol(&a, &b).unwrap_err().to_string();
        assert!(err.contains("evaluation.start.yaw differs"), "{err}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
