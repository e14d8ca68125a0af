//! `tables/compute.{md,csv}`: the wall-clock time the finished jobs used,
//! per arm, from each job's timing.csv.

use std::collections::BTreeMap;

use super::job_results::JobResults;
use super::stats;
use super::table::{Cell, Column, Table};

/// The compute the finished jobs used: wall-clock time per arm from each
/// job's timing.csv (Markdown, CSV).
pub fn tables(by_alg: &BTreeMap<usize, Vec<&JobResults>>) -> (String, String) {
    let mut table = Table::new(vec![
        Column::text("algorithm", "algorithm"),
        Column::number("jobs", "jobs"),
        Column::number("learner_steps", "learner steps per job"),
        Column::number("es_steps_mean", "ES steps per job, mean"),
        Column::number("hours", "hours, all jobs"),
        Column::split(
            &["minutes_median", "minutes_min", "minutes_max"],
            "minutes per job, median [min, max]",
            false,
        ),
    ]);
    let mut total = 0.0;
    for group in by_alg.values() {
        let minutes: Vec<f64> = group
            .iter()
            .filter_map(|j| j.wall_seconds)
            .map(|s| s / 60.0)
            .collect();
        if minutes.is_empty() {
            continue;
        }
        let hours = minutes.iter().sum::<f64>() / 60.0;
        total += hours;
        let steps = stats::median(
            group
                .iter()
                .map(|j| j.record.learner_steps as f64)
                .collect(),
        );
        let es = stats::mean(
            &group
                .iter()
                .map(|j| j.record.es_steps as f64)
                .collect::<Vec<_>>(),
        );
        let (lo, hi) = minutes
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &m| {
                (a.min(m), b.max(m))
            });
        let med = stats::median(minutes.clone());
        table.push(vec![
            Cell::text(group[0].algorithm.as_str()),
            Cell::count(minutes.len()),
            Cell::text(format!("{steps:.0}")),
            Cell::text(format!("{es:.0}")),
            Cell::both(format!("{hours:.4}"), format!("{hours:.2}")),
            Cell::split(
                vec![format!("{med:.2}"), format!("{lo:.2}"), format!("{hi:.2}")],
                format!("{med:.1} [{lo:.1}, {hi:.1}]"),
            ),
        ]);
    }
    let md = format!(
        "{PREAMBLE}{}\nAll arms: {total:.1} hours.\n",
        table.markdown()
    );
    (md, table.csv())
}

const PREAMBLE: &str = "# Compute used: wall-clock training time of the finished jobs\n\n\
    From each job's timing.csv (the seconds of each stretch of training up to its last \
    checkpoint, added up over the stretches; evaluations and ES phases included, work \
    redone after a kill not). Each job ran on the cores its run gave it (`--threads`), \
    beside whatever else the machine ran, so these are costs on that machine, not \
    benchmarks.\n\n";

#[cfg(test)]
mod tests {
    use super::*;
    use crate::results::job_results::fixture::job;
    use crate::results::job_results::wall_seconds;

    #[test]
    fn compute_adds_up_each_stretch_of_training() {
        let dir = std::env::temp_dir().join(format!("gaitlab_timing_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("timing.csv");
        // Two stretches: 100 s and 250 s to their last checkpoints, then 40 s.
        std::fs::write(
            &path,
            "learner_steps,es_steps,wall_seconds_this_session\n100,0,100.0\n200,0,250.0\n300,0,40.0\n",
        )
        .unwrap();
        assert_eq!(wall_seconds(&path).unwrap(), 290.0);
        std::fs::write(&path, "learner_steps,seconds\n100,1\n").unwrap();
        let err = wall_seconds(&path).unwrap_err().to_string();
        assert!(err.contains("wall_seconds_this_session"), "{err}");
        let _ = std::fs::remove_dir_all(&dir);
        // Jobs of 1, 2 and 3 minutes (job() gives seed k k minutes).
        let jobs: Vec<JobResults> = (1..=3).map(|k| job("eeppo", k, &[(true, 0.1)])).collect();
        let mut by_alg: BTreeMap<usize, Vec<&JobResults>> = BTreeMap::new();
        by_alg.insert(0, jobs.iter().collect());
        let (md, _) = tables(&by_alg);
        assert!(
            md.contains("| eeppo | 3 | 0 | 0 | 0.10 | 2.0 [1.0, 3.0] |"),
            "{md}"
        );
        assert!(md.contains("All arms: 0.1 hours."), "{md}");
    }
}
