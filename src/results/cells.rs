//! How the tables print numbers and tests: the paper's values, the
//! precision of a cell, p-values, bootstrap intervals.

use super::stats;

/// Paper values (Li et al., sec. 2.3 and Table 1).
pub mod paper {
    pub const TABLE1_ROLL: [f64; 4] = [0.030209, -0.004557, 0.069181, -0.086768];
    pub const TABLE1_PITCH: [f64; 4] = [0.015830, -0.004865, 0.058755, -0.030999];
    pub const EEPPO_RETURN: f64 = 3300.0;
    pub const SAC_RETURN: f64 = 2400.0;
    pub const EEPPO_CONVERGENCE: f64 = 1.6e6;
    pub const SAC_CONVERGENCE: f64 = 0.4e6;
    pub const EEPPO_SPEED: f64 = 0.67;
    pub const SAC_ROLL: [f64; 2] = [0.032048, 0.137727];
    pub const SAC_PITCH: [f64; 2] = [0.033433, 0.116447];
}

/// Mean and sample standard deviation (n - 1).
pub(crate) fn mean_std(v: &[f64]) -> (f64, f64) {
    (stats::mean(v), stats::sample_sd(v))
}

/// Below this many seeds a bootstrap interval is marked as such.
pub(crate) const SMALL_N: usize = 5;

/// Bootstrap resamples behind every interval of the tables and figures.
const BOOTSTRAP_REPS: usize = 10_000;

pub(crate) fn f(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.4}")
    } else {
        "n/a".into()
    }
}

/// Splits a permutation test enumerates; above, it draws this many at
/// random (Monte Carlo) and the table says so. 10 seeds against 10 make
/// C(20, 10) = 184 756 splits: exact.
pub(crate) const EXACT_SPLITS: usize = 1_000_000;

pub(crate) const PERMUTATION_DRAWS: usize = 20_000;

/// A p-value as a cell: three decimals, or two significant digits below
/// 0.001 (an exact test's smallest p is not 0).
pub(crate) fn p_cell(p: f64) -> String {
    if p < 0.001 {
        format!("{p:.1e}")
    } else {
        format!("{p:.3}")
    }
}

/// The exact sign-flip test's p over `d`, after `label`, or why there is
/// none (fewer than two differences).
pub(crate) fn sign_flip_cell(d: &[f64], label: &str) -> String {
    if d.len() < 2 {
        format!("n = {}: no test", d.len())
    } else {
        format!("{label}{:.4}", stats::sign_flip_test(d))
    }
}

/// Two-sided permutation p-value of the difference of means, as a cell:
/// exact when the splits can be enumerated, else marked "(MC)".
pub(crate) fn permutation_cell(x: &[f64], y: &[f64]) -> String {
    let p = stats::permutation_test(x, y, EXACT_SPLITS, PERMUTATION_DRAWS, 0);
    if stats::splits(x.len() + y.len(), x.len()) <= EXACT_SPLITS as f64 {
        p_cell(p)
    } else {
        format!("{} (MC)", p_cell(p))
    }
}

pub(crate) fn interval(x: &[f64], stat: fn(&[f64]) -> f64) -> (f64, f64) {
    stats::bootstrap_interval(x, stat, BOOTSTRAP_REPS, 0)
}

/// A CSV table's numbers: six decimals each.
pub(crate) fn six(v: &[f64]) -> Vec<String> {
    v.iter().map(|x| format!("{x:.6}")).collect()
}
