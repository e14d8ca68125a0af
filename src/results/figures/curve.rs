//! A held-out or eval.csv column over training, per arm: the mean over
//! seeds with its bootstrap band, and what a figure's title says of it.

use std::collections::BTreeMap;

use crate::plot::{Band, Line};
use crate::results::cells::{interval, SMALL_N};
use crate::results::job_results::{EvalRow, JobResults};
use crate::results::stats;

/// An eval.csv column, when the row has it.
pub(super) type EvalColumn = fn(&EvalRow) -> Option<f64>;

/// Mean over seeds with a bootstrap 95 % band (none for one seed), at the
/// evaluations all seeds of the group have, of `value` against `x`; None
/// unless every one of those rows has both.
pub(super) fn curve(
    group: &[&JobResults],
    value: EvalColumn,
    x: EvalColumn,
) -> Option<(Line, Option<Band>)> {
    let n = group.iter().map(|j| j.eval.len()).min().unwrap_or(0);
    let has = |j: &&JobResults| {
        j.eval[..n]
            .iter()
            .all(|r| value(r).is_some() && x(r).is_some())
    };
    if n == 0 || !group.iter().all(has) {
        return None;
    }
    let at = |j: &&JobResults, k: usize, column: EvalColumn| column(&j.eval[k]).unwrap_or(f64::NAN);
    let pts: Vec<(f64, f64, f64, f64)> = (0..n)
        .map(|k| {
            let v: Vec<f64> = group.iter().map(|j| at(j, k, value)).collect();
            let x = stats::mean(&group.iter().map(|j| at(j, k, x)).collect::<Vec<_>>());
            let (lo, hi) = interval(&v, stats::mean);
            (x, stats::mean(&v), lo, hi)
        })
        .collect();
    let seeds = match group.len() {
        1 => "1 seed".to_string(),
        n => format!("{n} seeds"),
    };
    Some((
        Line {
            label: format!("{} ({seeds})", group[0].algorithm),
            points: pts.iter().map(|p| (p.0, p.1)).collect(),
        },
        (group.len() > 1).then(|| Band {
            points: pts.iter().map(|p| (p.0, p.2, p.3)).collect(),
        }),
    ))
}

/// What a curve figure's shading is, for its legend: a 95 % bootstrap band
/// of the mean over seeds, and which arms have none (one seed); None when
/// no arm has a band.
pub(super) fn band_note(by_alg: &BTreeMap<usize, Vec<&JobResults>>) -> Option<&'static str> {
    band_note_of(&by_alg.values().map(Vec::len).collect::<Vec<_>>())
}

/// `band_note` for groups of these many seeds.
pub(super) fn band_note_of(seeds: &[usize]) -> Option<&'static str> {
    let few = seeds.iter().any(|n| (2..SMALL_N).contains(n));
    let every_arm = seeds.iter().all(|&n| n > 1);
    if seeds.iter().all(|&n| n == 1) {
        None
    } else if every_arm && !few {
        Some("95 % bootstrap band of the mean over seeds")
    } else if every_arm {
        Some("bootstrap band of the mean over seeds; under 5 seeds about their range, not 95 %")
    } else if few {
        Some("bootstrap band of the mean; under 5 seeds about their range, not 95 %; one seed none")
    } else {
        Some("95 % bootstrap band of the mean over seeds; one-seed arms none")
    }
}
