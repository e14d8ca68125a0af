//! The statistics of the tables: intervals and tests a reviewer can check.
//! Each follows a named reference (checked against it on fixed inputs by
//! `tests/stats.rs` with `tests/stats/reference.py`):
//!
//! - Wilson score interval of a proportion (scipy's
//!   `binomtest(k, n).proportion_ci(method="wilson")`);
//! - interquartile mean, the 25 % trimmed mean (scipy's `trim_mean(x, 0.25)`,
//!   rliable's `aggregate_iqm`), with a percentile bootstrap interval over
//!   seeds (rliable's `get_interval_estimates`, stratified bootstrap; one
//!   task, so a resampling of runs);
//! - probability of improvement P(X > Y) (rliable's
//!   `probability_of_improvement`: Mann-Whitney U / (n m), ties one half);
//! - Fisher's exact test on two proportions, two-sided (scipy's
//!   `fisher_exact`);
//! - a two-sided permutation test on the difference of means, exact for up
//!   to 20 000 splits, Monte Carlo beyond (scipy's `permutation_test`,
//!   `permutation_type="independent"`);
//! - Newcombe's hybrid score interval for a difference of two proportions
//!   (Newcombe 1998, method 10; statsmodels'
//!   `confint_proportions_2indep(method="newcomb")`);
//! - the sample standard deviation (n - 1).

use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// z for a two-sided 95 % interval.
pub const Z95: f64 = 1.959963984540054;

/// Wilson score interval for k successes in n trials.
pub fn wilson(k: usize, n: usize, z: f64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let (n, p) = (n as f64, k as f64 / n as f64);
    let z2 = z * z;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = z / (1.0 + z2 / n) * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

/// Newcombe's hybrid score interval (1998, method 10) for the difference
/// k_a/n_a - k_b/n_b of two independent proportions, from each side's
/// Wilson interval: it stays within [-1, 1] and is not degenerate at 0 or
/// n, where the Wald interval is.
pub fn newcombe_difference(k_a: usize, n_a: usize, k_b: usize, n_b: usize, z: f64) -> (f64, f64) {
    let (pa, pb) = (k_a as f64 / n_a as f64, k_b as f64 / n_b as f64);
    let ((la, ua), (lb, ub)) = (wilson(k_a, n_a, z), wilson(k_b, n_b, z));
    let d = pa - pb;
    (
        d - ((pa - la).powi(2) + (ub - pb).powi(2)).sqrt(),
        d + ((ua - pa).powi(2) + (pb - lb).powi(2)).sqrt(),
    )
}

/// "k of n [lo, hi]": a share of seeds with Wilson's 95 % interval (z =
/// 1.96), or "k of 1 (n = 1: no interval)": one seed is an observation.
pub fn seeds_of(k: usize, n: usize) -> String {
    if n == 1 {
        format!("{k} of 1 (n = 1: no interval)")
    } else {
        let (lo, hi) = wilson(k, n, 1.96);
        format!("{k} of {n} [{lo:.2}, {hi:.2}]")
    }
}

pub fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len().max(1) as f64
}

/// The median of the finite values (NaN when there are none).
pub fn median(mut v: Vec<f64>) -> f64 {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Sample standard deviation (n - 1); 0 for fewer than two values.
pub fn sample_sd(x: &[f64]) -> f64 {
    if x.len() < 2 {
        return 0.0;
    }
    let m = mean(x);
    (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (x.len() - 1) as f64).sqrt()
}

/// The interquartile mean: drop floor(n / 4) values from each end.
pub fn iqm(x: &[f64]) -> f64 {
    let mut v = x.to_vec();
    v.sort_by(f64::total_cmp);
    let cut = v.len() / 4;
    mean(&v[cut..v.len() - cut])
}

/// numpy's default (linear) percentile of sorted values, q in [0, 100].
fn percentile(sorted: &[f64], q: f64) -> f64 {
    let h = (sorted.len() - 1) as f64 * q / 100.0;
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

/// Percentile bootstrap interval of `stat` over resamples of `x`.
pub fn bootstrap_interval(
    x: &[f64],
    stat: fn(&[f64]) -> f64,
    reps: usize,
    seed: u64,
) -> (f64, f64) {
    if x.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut sample = vec![0.0; x.len()];
    let mut estimates: Vec<f64> = (0..reps)
        .map(|_| {
            for s in sample.iter_mut() {
                *s = x[rng.gen_range(0..x.len())];
            }
            stat(&sample)
        })
        .collect();
    estimates.sort_by(f64::total_cmp);
    (percentile(&estimates, 2.5), percentile(&estimates, 97.5))
}

/// P(X > Y) + P(X = Y) / 2 over all pairs (0.5 when the samples are equal).
pub fn probability_of_improvement(x: &[f64], y: &[f64]) -> f64 {
    if x.is_empty() || y.is_empty() {
        return f64::NAN;
    }
    let u: f64 = x
        .iter()
        .map(|a| {
            y.iter()
                .map(|b| match a.partial_cmp(b) {
                    Some(std::cmp::Ordering::Greater) => 1.0,
                    Some(std::cmp::Ordering::Equal) => 0.5,
                    _ => 0.0,
                })
                .sum::<f64>()
        })
        .sum();
    u / (x.len() * y.len()) as f64
}

fn ln_factorial(n: usize) -> f64 {
    (1..=n).map(|k| (k as f64).ln()).sum()
}

/// Two-sided Fisher exact test of a successes in n_a against b in n_b:
/// the total probability of tables no more likely than the observed one
/// (with scipy's relative tolerance 1 + 1e-7).
pub fn fisher_exact(a: usize, n_a: usize, b: usize, n_b: usize) -> f64 {
    let (k, n) = (a + b, n_a + n_b);
    let ln_choose = |n: usize, k: usize| ln_factorial(n) - ln_factorial(k) - ln_factorial(n - k);
    let p = |x: usize| (ln_choose(n_a, x) + ln_choose(n_b, k - x) - ln_choose(n, k)).exp();
    let (lo, hi) = (k.saturating_sub(n_b), k.min(n_a));
    let observed = p(a);
    let total: f64 = (lo..=hi)
        .map(p)
        .filter(|&q| q <= observed * (1.0 + 1e-7))
        .sum();
    total.min(1.0)
}

/// Two-sided permutation test of mean(x) - mean(y): exact over every split
/// when there are at most `max_exact` of them, otherwise `reps` random
/// permutations (then p counts the observed statistic, as scipy does).
pub fn permutation_test(x: &[f64], y: &[f64], max_exact: usize, reps: usize, seed: u64) -> f64 {
    let all: Vec<f64> = x.iter().chain(y).copied().collect();
    let (n, m) = (all.len(), x.len());
    if m == 0 || m == n {
        return f64::NAN;
    }
    let observed = (mean(x) - mean(y)).abs();
    // scipy compares with a relative tolerance of 1e-14 on the statistic.
    let at_least = |d: f64| d.abs() >= observed * (1.0 - 1e-14);
    let total = all.iter().sum::<f64>();
    let diff_of = |sum_x: f64| sum_x / m as f64 - (total - sum_x) / (n - m) as f64;
    let splits = binomial(n, m);
    if splits <= max_exact as f64 {
        let mut count = 0usize;
        let mut seen = 0usize;
        for_each_combination(n, m, &mut |idx| {
            seen += 1;
            let s: f64 = idx.iter().map(|&i| all[i]).sum();
            if at_least(diff_of(s)) {
                count += 1;
            }
        });
        count as f64 / seen as f64
    } else {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut v = all.clone();
        let mut count = 0usize;
        for _ in 0..reps {
            v.shuffle(&mut rng);
            if at_least(diff_of(v[..m].iter().sum())) {
                count += 1;
            }
        }
        (count + 1) as f64 / (reps + 1) as f64
    }
}

/// Two-sided exact sign-flip test of paired differences: the share of the
/// 2^n sign assignments whose |mean| is at least the observed one (NaN
/// for none, or more than 24 differences).
pub fn sign_flip_test(d: &[f64]) -> f64 {
    let n = d.len();
    if n == 0 || n > 24 {
        return f64::NAN;
    }
    let observed = mean(d).abs();
    let mut count = 0usize;
    for mask in 0..(1usize << n) {
        let s: f64 = d
            .iter()
            .enumerate()
            .map(|(i, x)| if mask >> i & 1 == 1 { -x } else { *x })
            .sum();
        if (s / n as f64).abs() >= observed * (1.0 - 1e-14) {
            count += 1;
        }
    }
    count as f64 / (1usize << n) as f64
}

/// The ways to split n values into groups of k and n - k, C(n, k).
pub fn splits(n: usize, k: usize) -> f64 {
    binomial(n, k)
}

fn binomial(n: usize, k: usize) -> f64 {
    (ln_factorial(n) - ln_factorial(k) - ln_factorial(n - k))
        .exp()
        .round()
}

fn for_each_combination(n: usize, k: usize, f: &mut dyn FnMut(&[usize])) {
    let mut idx: Vec<usize> = (0..k).collect();
    loop {
        f(&idx);
        let mut i = k;
        while i > 0 && idx[i - 1] == n - k + i - 1 {
            i -= 1;
        }
        if i == 0 {
            return;
        }
        idx[i - 1] += 1;
        for j in i..k {
            idx[j] = idx[j - 1] + 1;
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_sign_flip_test_counts_every_assignment() {
        // All ten of one sign: only they and their mirror are as extreme.
        let d = [1.0, 2.0, 0.5, 3.0, 1.0, 1.0, 2.0, 0.1, 4.0, 1.0];
        assert!((super::sign_flip_test(&d) - 2.0 / 1024.0).abs() < 1e-15);
        // A symmetric set: every assignment is at least as extreme as 0.
        assert_eq!(super::sign_flip_test(&[1.0, -1.0]), 1.0);
        // One of three negative (1, 1, -1; mean 1/3): the assignments with
        // |sum| >= 1 are all of them but none (sums -3..3 in odd steps).
        assert_eq!(super::sign_flip_test(&[1.0, 1.0, -1.0]), 1.0);
        // [3, 1, 1]: the sums are +-5, +-3 (twice each) and +-1; only +-5
        // reach the observed 5: 2 of 8.
        let p = super::sign_flip_test(&[3.0, 1.0, 1.0]);
        assert!((p - 0.25).abs() < 1e-15, "{p}");
        assert!(super::sign_flip_test(&[]).is_nan());
    }

    use super::*;

    #[test]
    fn small_cases_by_hand() {
        assert_eq!(iqm(&[1.0, 2.0, 3.0, 100.0]), 2.5);
        assert_eq!(probability_of_improvement(&[2.0, 3.0], &[1.0, 3.0]), 0.625);
        // 4/4 against 0/4: p = 2 / C(8, 4) = 2 / 70.
        assert!((fisher_exact(4, 4, 0, 4) - 2.0 / 70.0).abs() < 1e-12);
        // Two values each, all distinct: 6 splits, the observed and its
        // mirror are the extremes.
        assert!((permutation_test(&[3.0, 4.0], &[1.0, 2.0], 100, 0, 0) - 2.0 / 6.0).abs() < 1e-12);
        let (lo, hi) = wilson(0, 4, Z95);
        assert_eq!(lo, 0.0);
        assert!((hi - 0.4898908).abs() < 1e-6);
    }
}
