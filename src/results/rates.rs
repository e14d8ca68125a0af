//! `tables/rates.{md,csv}`: the body's roll and pitch rates over the final
//! policy's nominal-start episode (final_trajectory.csv), per arm: what
//! the paper's Fig. 7 shows ("fewer peaks" for EEPPO than for SAC), as
//! numbers. The paper defines no peak, so three measures: the rate's RMS,
//! its 99th percentile of |rate|, and the local maxima of |rate| above
//! `PEAK_RATE` per second.

use std::collections::BTreeMap;

use super::cells::six;
use super::job_results::{JobResults, TrajectoryRow};
use super::stats;
use super::table::{Cell, Column, Table};

/// The |rate| a local maximum must exceed to count as a peak, rad/s. Ours,
/// a round number: the paper defines no peak.
pub const PEAK_RATE: f64 = 1.0;

const PREAMBLE: &str =
    "# Roll and pitch rates of the final policy from the nominal start (Fig. 7)\n\n\
     From each job's final_trajectory.csv (the nominal start's episode, every control step): the \
     RMS of the roll and pitch rates, the 99th percentile of their magnitude, and the peaks per \
     second: local maxima of |rate| above 1 rad/s (a threshold of ours; the paper's Fig. 7 shows \
     the rates and calls EEPPO's peaks fewer without defining one). Per arm the mean over seeds \
     (SD in parentheses); an arm of one seed is an observation. A trot rolls with every diagonal \
     step, so a regular gait at 4 Hz with large steps has about 8 roll peaks per second: these \
     count the size of the rocking as well as its irregularity.\n\n";

/// One series' three measures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateMeasures {
    pub rms: f64,
    pub p99: f64,
    /// Local maxima of |rate| above `PEAK_RATE`, per second.
    pub peaks_per_s: f64,
}

impl RateMeasures {
    /// The measures of a rate sampled at `t`; None under two samples.
    pub fn of(t: &[f64], rate: &[f64]) -> Option<Self> {
        let n = rate.len();
        let duration = t.last()? - t.first()?;
        if n < 2 || duration <= 0.0 {
            return None;
        }
        let a: Vec<f64> = rate.iter().map(|r| r.abs()).collect();
        let rms = (a.iter().map(|x| x * x).sum::<f64>() / n as f64).sqrt();
        let mut sorted = a.clone();
        sorted.sort_by(f64::total_cmp);
        let p99 = sorted[((0.99 * n as f64) as usize).min(n - 1)];
        let peaks = (1..n - 1)
            .filter(|&i| a[i] > PEAK_RATE && a[i] > a[i - 1] && a[i] >= a[i + 1])
            .count();
        Some(Self {
            rms,
            p99,
            peaks_per_s: peaks as f64 / duration,
        })
    }
}

/// A job's roll and pitch measures; None when its trajectory is too short.
fn job_measures(rows: &[TrajectoryRow]) -> Option<(RateMeasures, RateMeasures)> {
    let t: Vec<f64> = rows.iter().map(|r| r.t).collect();
    let roll: Vec<f64> = rows.iter().map(|r| r.roll_rate).collect();
    let pitch: Vec<f64> = rows.iter().map(|r| r.pitch_rate).collect();
    Some((RateMeasures::of(&t, &roll)?, RateMeasures::of(&t, &pitch)?))
}

/// The Markdown page and the CSV file.
pub fn tables(by_alg: &BTreeMap<usize, Vec<&JobResults>>) -> (String, String) {
    let mut columns = vec![
        Column::text("algorithm", "algorithm"),
        Column::number("seeds", "seeds"),
    ];
    for axis in ["roll", "pitch"] {
        for (csv, header) in [
            ("rms", "rate RMS (rad/s)"),
            ("p99", "|rate| 99th pct (rad/s)"),
            ("peaks_per_s", "peaks per s"),
        ] {
            columns.push(Column::split(
                &[&format!("{axis}_{csv}_mean"), &format!("{axis}_{csv}_sd")],
                &format!("{axis} {header}"),
                true,
            ));
        }
    }
    let mut t = Table::new(columns);
    for group in by_alg.values() {
        let measured: Vec<(RateMeasures, RateMeasures)> = group
            .iter()
            .filter_map(|j| job_measures(&j.trajectory))
            .collect();
        if measured.is_empty() {
            continue;
        }
        let n = measured.len();
        let mut row = vec![Cell::text(group[0].algorithm.as_str()), Cell::count(n)];
        for axis in [0, 1] {
            let of = |f: fn(&RateMeasures) -> f64| -> Vec<f64> {
                measured
                    .iter()
                    .map(|m| f(if axis == 0 { &m.0 } else { &m.1 }))
                    .collect()
            };
            for v in [of(|m| m.rms), of(|m| m.p99), of(|m| m.peaks_per_s)] {
                let (mean, sd) = (stats::mean(&v), stats::sample_sd(&v));
                let text = if n == 1 {
                    format!("{mean:.3}")
                } else {
                    format!("{mean:.3} ({sd:.3})")
                };
                row.push(Cell::split(six(&[mean, sd]), text));
            }
        }
        t.push(row);
    }
    (format!("{PREAMBLE}{}", t.markdown()), t.csv())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rate_s_peaks_are_its_local_maxima_above_the_threshold_per_second() {
        // 2 s at 100 Hz: a 4 Hz sine of amplitude 2 rad/s has 16 maxima of
        // |rate| (two per period), all above 1 rad/s; amplitude 0.5 has none.
        let t: Vec<f64> = (0..=200).map(|k| k as f64 / 100.0).collect();
        let wave = |a: f64| -> Vec<f64> {
            t.iter()
                .map(|t| a * (2.0 * std::f64::consts::PI * 4.0 * t + 0.3).sin())
                .collect()
        };
        let big = RateMeasures::of(&t, &wave(2.0)).unwrap();
        assert_eq!(big.peaks_per_s, 8.0);
        assert!((big.rms - 2.0 / 2f64.sqrt()).abs() < 0.01, "{}", big.rms);
        assert!(big.p99 > 1.95 && big.p99 <= 2.0, "{}", big.p99);
        let small = RateMeasures::of(&t, &wave(0.5)).unwrap();
        assert_eq!(small.peaks_per_s, 0.0);
        assert!(RateMeasures::of(&t[..1], &wave(1.0)[..1]).is_none());
    }
}
