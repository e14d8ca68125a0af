//! Each arm's held-out figures, computed once (issue 30, step 2): what the
//! held-out table shows and what the tables beside it compare.

use std::collections::BTreeMap;

use super::cells::interval;
use super::job_results::{gaits_scored, has_held_out, nominal_success, success, trots, JobResults};
use super::stats;
use crate::env::EndReason;

/// Seeds trotting, over an arm whose every job has its episodes' gaits.
#[derive(Debug, Clone, PartialEq)]
pub struct Trotting {
    /// Seeds that trot, and Wilson's 95 % interval of their share.
    pub seeds: usize,
    pub interval: (f64, f64),
    /// The trot success probability per seed: mean and sample SD.
    pub mean: f64,
    pub sd: f64,
}

/// One arm over its seeds with held-out episodes.
#[derive(Clone)]
pub struct ArmSummary<'a> {
    pub algorithm: &'a str,
    pub jobs: Vec<&'a JobResults>,
    /// Held-out starts per seed (the first job's).
    pub starts: usize,
    /// Seeds that succeed, and Wilson's 95 % interval of their share.
    pub succeeded: usize,
    pub success_interval: (f64, f64),
    /// Per seed: the success probability, the held-out return and speed.
    pub success: Vec<f64>,
    pub returns: Vec<f64>,
    pub speeds: Vec<f64>,
    /// Bootstrap intervals of the interquartile means.
    pub success_iqm_interval: (f64, f64),
    pub return_iqm_interval: (f64, f64),
    /// Episodes per end reason over every seed, in `EndReason::ALL` order.
    pub ends: BTreeMap<&'static str, usize>,
    /// Seeds whose nominal start succeeds.
    pub nominal: usize,
    /// `None` when some job has no gaits (records from before them).
    pub trotting: Option<Trotting>,
}

impl<'a> ArmSummary<'a> {
    /// The arms in presentation order, each with the jobs that have
    /// held-out episodes; arms with none are left out.
    pub fn all(by_alg: &'a BTreeMap<usize, Vec<&'a JobResults>>) -> Vec<Self> {
        by_alg
            .values()
            .map(|g| {
                let jobs: Vec<&JobResults> =
                    g.iter().copied().filter(|j| has_held_out(j)).collect();
                (g[0].algorithm.as_str(), jobs)
            })
            .filter(|(_, jobs)| !jobs.is_empty())
            .map(|(algorithm, jobs)| Self::of(algorithm, jobs))
            .collect()
    }

    pub fn of(algorithm: &'a str, jobs: Vec<&'a JobResults>) -> Self {
        let n = jobs.len();
        let succeeded = jobs.iter().filter(|j| success(j)).count();
        let per_seed = |f: fn(&JobResults) -> f64| jobs.iter().map(|j| f(j)).collect::<Vec<f64>>();
        let success_rates = per_seed(|j| j.record.held_out.success_rate);
        let returns = per_seed(|j| j.record.held_out.mean_return);
        let mut ends: BTreeMap<&'static str, usize> =
            EndReason::ALL.iter().map(|r| (r.name(), 0)).collect();
        for j in &jobs {
            for (r, c) in &j.record.held_out.end_reasons {
                if let Some(e) = ends.get_mut(r.as_str()) {
                    *e += c;
                }
            }
        }
        let trotting = gaits_scored(&jobs).then(|| {
            let seeds = jobs.iter().filter(|j| trots(j)).count();
            let t: Vec<f64> = jobs
                .iter()
                .filter_map(|j| j.record.held_out.trot_success_rate)
                .collect();
            Trotting {
                seeds,
                interval: stats::wilson(seeds, n, stats::Z95),
                mean: stats::mean(&t),
                sd: stats::sample_sd(&t),
            }
        });
        Self {
            algorithm,
            starts: jobs[0].record.held_out.episodes,
            succeeded,
            success_interval: stats::wilson(succeeded, n, stats::Z95),
            success_iqm_interval: interval(&success_rates, stats::iqm),
            return_iqm_interval: interval(&returns, stats::iqm),
            speeds: per_seed(|j| j.record.held_out.mean_speed),
            success: success_rates,
            returns,
            ends,
            nominal: jobs.iter().filter(|j| nominal_success(j)).count(),
            trotting,
            jobs,
        }
    }

    pub fn n(&self) -> usize {
        self.jobs.len()
    }
}
