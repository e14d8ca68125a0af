//! rliable's figures (Agarwal et al. 2021) of the final held-out success:
//! the performance profile and the interval estimates.

use std::collections::BTreeMap;

use crate::plot::{Band, Line, Panel};
use crate::results::cells::{interval, SMALL_N};
use crate::results::job_results::{has_held_out, JobResults};
use crate::results::stats;

/// The performance profile (Agarwal et al. 2021, rliable) of the final
/// held-out success probability: for tau from 0 to 1, the share of an
/// arm's seeds at or above tau, with a bootstrap band over seeds; None
/// when no arm has a held-out evaluation.
pub(super) fn performance_profile(by_alg: &BTreeMap<usize, Vec<&JobResults>>) -> Option<Panel> {
    let taus: Vec<f64> = (0..=20).map(|k| k as f64 / 20.0).collect();
    let mut lines = Vec::new();
    let mut bands = Vec::new();
    for g in by_alg.values() {
        let scores: Vec<f64> = g
            .iter()
            .filter(|j| has_held_out(j))
            .map(|j| j.record.held_out.success_rate)
            .collect();
        if scores.is_empty() {
            continue;
        }
        let at = |tau: f64| -> Vec<f64> {
            scores
                .iter()
                .map(|&s| if s >= tau { 1.0 } else { 0.0 })
                .collect()
        };
        let n = scores.len();
        lines.push(Line {
            label: format!(
                "{} ({n} seed{})",
                g[0].algorithm,
                if n == 1 { "" } else { "s" }
            ),
            points: taus.iter().map(|&t| (t, stats::mean(&at(t)))).collect(),
        });
        bands.push((n > 1).then(|| {
            Band {
                points: taus
                    .iter()
                    .map(|&t| {
                        let (lo, hi) = interval(&at(t), stats::mean);
                        (t, lo, hi)
                    })
                    .collect(),
            }
        }));
    }
    if lines.is_empty() {
        return None;
    }
    let few = by_alg.values().any(|g| (2..SMALL_N).contains(&g.len()));
    let band = if few {
        "band: bootstrap; under 5 seeds, a range"
    } else {
        "band: 95 % bootstrap over seeds"
    };
    let mut panel = Panel::lines(
        "Performance profile: held-out success",
        &format!("tau, held-out success probability ({band})"),
        "share of seeds >= tau",
        lines,
    );
    panel.bands = bands;
    Some(panel)
}

/// The IQM and the mean of each arm's final held-out success probability
/// over seeds (Agarwal et al. 2021's interval estimates): per arm, at x =
/// its rank, a tick at the estimate and a bar over its bootstrap interval
/// (none for one seed); None when no arm has a held-out evaluation.
pub(super) fn interval_estimates(by_alg: &BTreeMap<usize, Vec<&JobResults>>) -> Option<Vec<Panel>> {
    let arms: Vec<(&str, Vec<f64>)> = by_alg
        .values()
        .map(|g| {
            let scores: Vec<f64> = g
                .iter()
                .filter(|j| has_held_out(j))
                .map(|j| j.record.held_out.success_rate)
                .collect();
            (g[0].algorithm.as_str(), scores)
        })
        .filter(|(_, s)| !s.is_empty())
        .collect();
    if arms.is_empty() {
        return None;
    }
    let few = arms.iter().any(|(_, s)| (2..SMALL_N).contains(&s.len()));
    let band = if few {
        "bars: bootstrap; under 5 seeds, a range"
    } else {
        "bars: 95 % bootstrap over seeds"
    };
    let panel = |name: &str, stat: fn(&[f64]) -> f64| {
        let lines = arms
            .iter()
            .enumerate()
            .map(|(k, (arm, scores))| {
                let x = k as f64;
                let est = stat(scores);
                let (lo, hi) = if scores.len() > 1 {
                    interval(scores, stat)
                } else {
                    (est, est)
                };
                Line {
                    label: format!(
                        "{arm} ({} seed{})",
                        scores.len(),
                        if scores.len() == 1 { "" } else { "s" }
                    ),
                    points: vec![(x - 0.25, est), (x + 0.25, est), (x, est), (x, lo), (x, hi)],
                }
            })
            .collect();
        Panel::lines(
            &format!("{name} of the final held-out success"),
            &format!("arm, in the legend's order ({band})"),
            "success probability",
            lines,
        )
    };
    Some(vec![panel("IQM", stats::iqm), panel("Mean", stats::mean)])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::results::job_results::fixture::job;

    #[test]
    fn the_performance_profile_is_the_share_of_seeds_at_or_above_each_tau() {
        // Seeds at held-out success 1/3, 2/3 and 1 (3 starts each).
        let jobs = [
            job("eeppo", 1, &[(true, 0.1), (false, 0.1), (false, 0.1)]),
            job("eeppo", 2, &[(true, 0.1), (true, 0.1), (false, 0.1)]),
            job("eeppo", 3, &[(true, 0.1), (true, 0.1), (true, 0.1)]),
        ];
        let mut by_alg: BTreeMap<usize, Vec<&JobResults>> = BTreeMap::new();
        by_alg.entry(0).or_default().extend(jobs.iter());
        let panel = performance_profile(&by_alg).unwrap();
        let line = &panel.lines[0].points;
        let at = |tau: f64| line.iter().find(|p| (p.0 - tau).abs() < 1e-9).unwrap().1;
        assert_eq!(at(0.0), 1.0);
        assert_eq!(at(0.3), 1.0);
        assert!((at(0.5) - 2.0 / 3.0).abs() < 1e-12);
        assert!((at(0.7) - 1.0 / 3.0).abs() < 1e-12);
        assert_eq!(at(1.0), 1.0 / 3.0);
        assert!(line.windows(2).all(|w| w[1].1 <= w[0].1), "non-increasing");
        assert!(panel.x_label.contains("under 5 seeds"), "{}", panel.x_label);
    }

    #[test]
    fn interval_estimates_mark_each_arms_iqm_and_mean_over_its_interval() {
        let jobs = [
            job("eeppo", 1, &[(true, 0.1), (false, 0.1), (false, 0.1)]),
            job("eeppo", 2, &[(true, 0.1), (true, 0.1), (false, 0.1)]),
            job("sac", 1, &[(true, 0.1), (true, 0.1), (true, 0.1)]),
        ];
        let mut by_alg: BTreeMap<usize, Vec<&JobResults>> = BTreeMap::new();
        by_alg.entry(0).or_default().extend(&jobs[..2]);
        by_alg.entry(2).or_default().push(&jobs[2]);
        let panels = interval_estimates(&by_alg).unwrap();
        let mean = &panels[1].lines;
        // EEPPO: mean 1/2 at x = 0, its bar inside [1/3, 2/3]; SAC's one
        // seed at x = 1 with no bar.
        assert!((mean[0].points[0].1 - 0.5).abs() < 1e-12 && mean[0].points[2].0 == 0.0);
        let (lo, hi) = (mean[0].points[3].1, mean[0].points[4].1);
        assert!(lo >= 1.0 / 3.0 - 1e-12 && hi <= 2.0 / 3.0 + 1e-12 && lo < hi);
        assert!(mean[1].points.iter().all(|p| p.1 == 1.0) && mean[1].points[2].0 == 1.0);
        assert!(panels[0].x_label.contains("under 5 seeds"));
    }
}
