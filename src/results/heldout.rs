//! `tables/heldout.{md,csv}`: each arm's held-out evaluation, then every
//! pair of arms tested against each other (Markdown only).

use super::arms::ArmSummary;
use super::cells::{p_cell, permutation_cell, six, SMALL_N};
use super::stats;
use super::table::{Cell, Column, Table};
use crate::env::EndReason;

const PREAMBLE: &str = "# Held-out evaluation: the final policies on starts no training, ES or selection has seen\n\n\
     Every final policy runs the experiment's `evaluation.episodes` held-out starts (perturbed joints, \
     heading and base velocity, drawn from the `evaluation.seed` stream; the same starts for every \
     job). An episode succeeds when it reaches the time limit without a termination at a mean \
     forward speed of at least `evaluation.min_speed`; a seed's score is the share of its starts \
     that succeed, and a seed succeeds when that share is at least 1/2. Intervals are 95 %: \
     Wilson's for the share of seeds that succeed, percentile bootstrap over seeds (10 000 \
     resamples) for interquartile means (IQM, the 25 % trimmed mean; Agarwal et al. 2021). \
     SD is the sample standard deviation over seeds; an arm of one seed is an observation, with \
     no interval; a bootstrap interval over 2 to 4 seeds is marked (n < 5): it has at most \
     C(2n - 1, n) distinct resamples (35 for 4 seeds) and covers poorly, so read it as the range of \
     the resampled IQM, not as a 95 % interval. A trot success is a success whose gait, from the episode's foot contacts, is a \
     trot (`gaitlab::gait`: the diagonal pairs together, the pairs half a cycle apart, each foot \
     within 0.125 cycle); a seed trots when at least half of its starts are trot successes. \
     \"not scored\": records without gaits.\n\n";

const BETWEEN: &str = "\n## Between arms\n\n\
     P(A > B): probability of improvement of A over B on the per-seed success probability \
     (Mann-Whitney U / (n m); rliable). Fisher: two-sided exact test on seeds succeeded, and on \
     seeds trotting. Permutation: two-sided permutation test on the difference of means over \
     seeds, of the success probability and of the held-out return; exact (every split of the \
     seeds enumerated) up to 10^6 splits, else 20 000 random splits, marked (MC). With a handful \
     of seeds per arm these tests can detect only large effects; an arm of one seed is tested \
     against nothing.\n\n";

/// The Markdown page and the CSV file.
pub fn tables(arms: &[ArmSummary]) -> (String, String) {
    let table = per_arm(arms);
    let mut md = format!("{PREAMBLE}{}", table.markdown());
    if arms.is_empty() {
        md.push_str(
            "\nNo finished job has a held-out evaluation (results older than the protocol).\n",
        );
    } else {
        md.push_str(BETWEEN);
        md.push_str(&between(arms).markdown());
    }
    (md, table.csv())
}

fn columns() -> Vec<Column> {
    let ends: Vec<String> = EndReason::ALL
        .iter()
        .map(|r| format!("ends_{}", r.name()))
        .collect();
    let ends: Vec<&str> = ends.iter().map(String::as_str).collect();
    vec![
        Column::text("algorithm", "algorithm"),
        Column::number("seeds", "seeds"),
        Column::number("starts", "starts per seed"),
        Column::split(
            &["seeds_succeeded", "seed_success_low", "seed_success_high"],
            "seeds succeeded [95 % CI]",
            false,
        ),
        Column::split(
            &["success_mean", "success_sd"],
            "success probability, mean (SD)",
            false,
        ),
        Column::split(
            &["success_iqm", "success_iqm_low", "success_iqm_high"],
            "IQM [95 % CI]",
            false,
        ),
        Column::split(
            &["seeds_trotting", "seed_trot_low", "seed_trot_high"],
            "seeds trotting [95 % CI]",
            false,
        ),
        Column::split(
            &["trot_success_mean", "trot_success_sd"],
            "trot success probability, mean (SD)",
            false,
        ),
        Column::split(
            &["return_mean", "return_sd"],
            "held-out return, mean (SD)",
            false,
        ),
        Column::split(
            &["return_iqm", "return_iqm_low", "return_iqm_high"],
            "IQM [95 % CI]",
            false,
        ),
        Column::split(&["speed_mean", "speed_sd"], "speed (m/s), mean (SD)", false),
        Column::split(&ends, "end reasons (all episodes)", false),
        Column::number("nominal_succeeded", "nominal start succeeded"),
    ]
}

/// How an arm's spread reads: one seed has no interval or SD; a bootstrap
/// over fewer than `SMALL_N` seeds has at most C(2n-1, n) distinct
/// resamples (35 for n = 4), marked, not read as 95 %.
struct Spread {
    n: usize,
}

impl Spread {
    fn ci(&self, (lo, hi): (f64, f64), digits: usize) -> String {
        if self.n == 1 {
            " (n = 1: no interval)".to_string()
        } else {
            format!(" [{lo:.digits$}, {hi:.digits$}]")
        }
    }

    fn boot(&self, interval: (f64, f64), digits: usize) -> String {
        if self.n > 1 && self.n < SMALL_N {
            format!("{} (n < {SMALL_N})", self.ci(interval, digits))
        } else {
            self.ci(interval, digits)
        }
    }

    fn sd(&self, v: f64, digits: usize) -> String {
        if self.n == 1 {
            String::new()
        } else {
            format!(" ({v:.digits$})")
        }
    }
}

fn per_arm(arms: &[ArmSummary]) -> Table {
    let mut t = Table::new(columns());
    for a in arms {
        let n = a.n();
        let s = Spread { n };
        let (lo, hi) = a.success_interval;
        let (pm, psd, piqm) = (
            stats::mean(&a.success),
            stats::sample_sd(&a.success),
            stats::iqm(&a.success),
        );
        let (rm, rsd, riqm) = (
            stats::mean(&a.returns),
            stats::sample_sd(&a.returns),
            stats::iqm(&a.returns),
        );
        let (sm, ssd) = (stats::mean(&a.speeds), stats::sample_sd(&a.speeds));
        let (plo, phi) = a.success_iqm_interval;
        let (rlo, rhi) = a.return_iqm_interval;
        let (seeds_trotting, trot_probability) = match &a.trotting {
            Some(tr) => (
                Cell::split(
                    [tr.seeds.to_string()]
                        .into_iter()
                        .chain(six(&[tr.interval.0, tr.interval.1]))
                        .collect(),
                    format!("{} of {n}{}", tr.seeds, s.ci(tr.interval, 2)),
                ),
                Cell::split(
                    six(&[tr.mean, tr.sd]),
                    format!("{:.3}{}", tr.mean, s.sd(tr.sd, 3)),
                ),
            ),
            None => (
                Cell::split(vec![String::new(); 3], "not scored"),
                Cell::split(vec![String::new(); 2], "not scored"),
            ),
        };
        let ends_text: Vec<String> = a
            .ends
            .iter()
            .filter(|(_, c)| **c > 0)
            .map(|(r, c)| format!("{r} {c}"))
            .collect();
        // In `EndReason::ALL` order, as the header names them.
        let ends_csv = EndReason::ALL
            .map(|r| a.ends[r.name()].to_string())
            .to_vec();
        t.push(vec![
            Cell::text(a.algorithm),
            Cell::count(n),
            Cell::count(a.starts),
            Cell::split(
                [a.succeeded.to_string()]
                    .into_iter()
                    .chain(six(&[lo, hi]))
                    .collect(),
                format!("{} of {n}{}", a.succeeded, s.ci((lo, hi), 2)),
            ),
            Cell::split(six(&[pm, psd]), format!("{pm:.3}{}", s.sd(psd, 3))),
            Cell::split(
                six(&[piqm, plo, phi]),
                format!("{piqm:.3}{}", s.boot((plo, phi), 3)),
            ),
            seeds_trotting,
            trot_probability,
            Cell::split(six(&[rm, rsd]), format!("{rm:.1}{}", s.sd(rsd, 1))),
            Cell::split(
                six(&[riqm, rlo, rhi]),
                format!("{riqm:.1}{}", s.boot((rlo, rhi), 1)),
            ),
            Cell::split(six(&[sm, ssd]), format!("{sm:.3}{}", s.sd(ssd, 3))),
            Cell::split(ends_csv, ends_text.join(", ")),
            Cell::split(vec![a.nominal.to_string()], format!("{} of {n}", a.nominal)),
        ]);
    }
    t
}

/// Every pair of arms: probability of improvement, Fisher's exact tests on
/// seeds succeeded and trotting, permutation tests on the means.
fn between(arms: &[ArmSummary]) -> Table {
    let mut t = Table::new(vec![
        Column::markdown_only("A", false),
        Column::markdown_only("B", false),
        Column::markdown_only("P(A > B), success probability", true),
        Column::markdown_only("Fisher p, seeds succeeded", true),
        Column::markdown_only("Fisher p, seeds trotting", true),
        Column::markdown_only("permutation p, success probability", true),
        Column::markdown_only("permutation p, held-out return", true),
    ]);
    for (i, a) in arms.iter().enumerate() {
        for b in arms.iter().skip(i + 1) {
            let mut row = vec![a.algorithm.to_string(), b.algorithm.to_string()];
            if a.n() < 2 || b.n() < 2 {
                row.push(format!("n = {} against n = {}: no test", a.n(), b.n()));
                row.extend(std::iter::repeat_n(String::new(), 4));
            } else {
                let trot_p = match (&a.trotting, &b.trotting) {
                    (Some(ta), Some(tb)) => {
                        p_cell(stats::fisher_exact(ta.seeds, a.n(), tb.seeds, b.n()))
                    }
                    _ => "not scored".into(),
                };
                row.extend([
                    format!(
                        "{:.3}",
                        stats::probability_of_improvement(&a.success, &b.success)
                    ),
                    p_cell(stats::fisher_exact(a.succeeded, a.n(), b.succeeded, b.n())),
                    trot_p,
                    permutation_cell(&a.success, &b.success),
                    permutation_cell(&a.returns, &b.returns),
                ]);
            }
            t.push(row.into_iter().map(Cell::markdown_only).collect());
        }
    }
    t
}
