//! `gaitlab bench scaling`: how a machine's cores are best spent on an
//! experiment's jobs.

use std::path::Path;
use std::time::Instant;

/// `gaitlab bench scaling`: how a machine's cores are best spent on an
/// experiment's jobs. Runs `algorithm` of `file` for `steps` learner steps
/// (its evaluation and ES schedule as the file says) as one job on one
/// thread, one job on every core, and one job per core side by side, and
/// prints learner steps/s of the whole machine for each layout with the
/// speed-up over one job on one thread.
pub fn bench_scaling(
    file: &Path,
    algorithm: &str,
    steps: u64,
    out: Option<&Path>,
) -> anyhow::Result<()> {
    use crate::experiment::{runner, Algorithm, ExperimentConfig};
    let base = ExperimentConfig::from_file(file).map_err(anyhow::Error::msg)?;
    let algorithm: Algorithm = serde_yaml_ng::from_str(algorithm)
        .map_err(|e| anyhow::anyhow!("bench scaling: algorithm '{algorithm}': {e}"))?;
    let cores = runner::available_cores();
    let root = std::env::temp_dir().join(format!("gaitlab-bench-scaling-{}", std::process::id()));
    let mut report = format!(
        "# gaitlab bench scaling {} --algorithm {} --steps {steps}\n\n\
         {} jobs of `{}` for {steps} learner steps each (its evaluations and ES phases as the file \
         sets them), on this machine's {cores} cores in three layouts. Steps/s = learner steps of all \
         jobs over the wall clock of the layout.\n\n\
         | layout | jobs | threads per job | wall s | steps/s (machine) | vs one job on one thread |\n\
         |---|---:|---:|---:|---:|---:|\n",
        file.display(),
        algorithm.name(),
        algorithm.name(),
        file.display()
    );
    let layouts = [
        ("one job, one thread", 1usize, 1usize),
        ("one job, every core", 1, cores),
        ("one job per core", cores, 1),
    ];
    let mut rates = Vec::new();
    let result = (|| -> anyhow::Result<()> {
        for (name, jobs, threads) in layouts {
            let mut cfg = base.clone();
            cfg.name = format!("scaling_{jobs}x{threads}");
            cfg.results = root.clone();
            cfg.archive = None;
            cfg.algorithms = vec![algorithm];
            cfg.budgets.clear();
            cfg.total_steps = steps;
            cfg.seeds = (1..=jobs as u64).collect();
            cfg.parallel_jobs = jobs;
            let (wall, rate) = layout_rate(&cfg, threads)?;
            rates.push(rate);
            report.push_str(&format!(
                "| {name} | {jobs} | {threads} | {wall:.1} | {rate:.0} | {:.2} |\n",
                rate / rates[0]
            ));
        }
        Ok(())
    })();
    let _ = std::fs::remove_dir_all(&root);
    result?;
    report.push_str(&advice(&rates));
    super::harness::publish(&report, out)
}

/// Runs one layout's jobs on `threads` each; its wall-clock seconds and
/// learner steps per second of the whole machine.
fn layout_rate(
    cfg: &crate::experiment::ExperimentConfig,
    threads: usize,
) -> anyhow::Result<(f64, f64)> {
    use crate::experiment::runner;
    let started = Instant::now();
    let options = runner::RunOptions {
        threads: Some(threads),
        restart: false,
    };
    let records = runner::run_jobs(cfg, &cfg.jobs(), &options).map_err(anyhow::Error::msg)?;
    let wall = started.elapsed().as_secs_f64();
    let total: u64 = records.iter().map(|r| r.learner_steps).sum();
    Ok((wall, total as f64 / wall))
}

/// What the three layouts' rates (one job on one thread, one job on every
/// core, one job per core) say to set.
fn advice(rates: &[f64]) -> String {
    let alone = if rates[1] > rates[0] {
        "so a job alone takes them all (`threads_per_job` unset)"
    } else {
        "so a job alone is no faster on them: set `threads_per_job: 1`"
    };
    let many = if rates[2] >= rates[1] {
        "so a sweep runs one job per core (`parallel_jobs` = the core count)"
    } else {
        "so a sweep runs its jobs one at a time on every core (`parallel_jobs: 1`)"
    };
    format!(
        "\nA job alone: every core gives {:.2}x one core, {alone}. Many jobs: one job per core gives \
         {:.2}x one job on every core, {many}.\n",
        rates[1] / rates[0],
        rates[2] / rates[1],
    )
}
