//! A comparison's row: each side's seeds walking and trotting, with
//! Wilson's intervals, the difference of the shares with Newcombe's, and the
//! exact tests between the sides.

use super::{Comparison, SeedScore, Side};
use crate::experiment::evaluation::seed_succeeds;
use crate::results::cells::{p_cell, permutation_cell};
use crate::results::stats;
use crate::results::table::{Cell, Column};

pub(super) fn columns() -> Vec<Column> {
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
        Column::split(
            &[
                "walk_difference",
                "walk_difference_low",
                "walk_difference_high",
            ],
            "seeds walk, A - B [95 % CI]",
            false,
        ),
        Column::number("fisher_walk", "Fisher p, walk"),
        Column::split(&["a_trots", "b_trots"], "seeds trot, A against B", false),
        Column::split(
            &[
                "trot_difference",
                "trot_difference_low",
                "trot_difference_high",
            ],
            "seeds trot, A - B [95 % CI]",
            false,
        ),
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
pub(super) fn label(side: &Side) -> String {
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
    Cell::split(
        vec![
            k.to_string(),
            n.to_string(),
            format!("{lo:.6}"),
            format!("{hi:.6}"),
        ],
        stats::seeds_of(k, n),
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

    fn no_test_text(&self) -> String {
        format!("n = {} against n = {}: no test", self.a.len(), self.b.len())
    }

    fn no_test(&self) -> Cell {
        Cell::both("", self.no_test_text())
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

    /// The difference of the shares of seeds, k_a/n_a - k_b/n_b, with
    /// Newcombe's 95 % interval, or why there is none.
    fn difference(&self, k_a: usize, k_b: usize) -> Cell {
        if !self.tested() {
            return Cell::split(vec![String::new(); 3], self.no_test_text());
        }
        let (na, nb) = (self.a.len(), self.b.len());
        let d = k_a as f64 / na as f64 - k_b as f64 / nb as f64;
        let (lo, hi) = stats::newcombe_difference(k_a, na, k_b, nb, stats::Z95);
        Cell::split(
            vec![format!("{d:.6}"), format!("{lo:.6}"), format!("{hi:.6}")],
            format!("{d:+.2} [{lo:.2}, {hi:.2}]"),
        )
    }

    /// Seeds trotting on each side, their difference and Fisher's test,
    /// when both are scored.
    fn trot_cells(&self) -> (Cell, Cell, Cell) {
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
                self.difference(x, y),
                self.test(stats::fisher_exact(x, na, y, nb)),
            ),
            _ => (
                Cell::split(vec![String::new(); 2], "not scored"),
                Cell::split(vec![String::new(); 3], "not scored"),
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
    let (trot_text, trot_difference, fisher_trot) = pair.trot_cells();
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
        pair.difference(walks(a), walks(b)),
        pair.test(stats::fisher_exact(walks(a), na, walks(b), nb)),
        trot_text,
        trot_difference,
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
    use std::path::PathBuf;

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
        // Newcombe's interval of 10 of 10 against 0 of 10 (statsmodels:
        // 0.6075 to 1; tests/stats.rs checks the function itself).
        assert_eq!(same["seeds walk, A - B [95 % CI]"], "+1.00 [0.61, 1.00]");
        assert_eq!(same["seeds trot, A - B [95 % CI]"], "+1.00 [0.61, 1.00]");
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
            "seeds walk, A - B [95 % CI]",
            "seeds trot, A - B [95 % CI]",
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
        assert_eq!(r["seeds trot, A - B [95 % CI]"], "not scored");
        assert_eq!(r["Fisher p, trot"], "not scored");
    }
}
