//! `gaitlab experiment FILE`: the algorithm x seed jobs in parallel, a
//! progress bar per job; `--list`, `--job ID` and `--emit slurm` for running
//! beyond one machine.

use super::error::{ExperimentError, Result};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use indicatif::{MultiProgress, ProgressBar, ProgressStyle};

use super::config::{ExperimentConfig, Job};
use super::trainer::{run_job, FinalRecord};

fn bar(multi: &MultiProgress, job: &Job, total: u64) -> ProgressBar {
    let b = multi.add(ProgressBar::new(total));
    b.set_style(
        ProgressStyle::with_template(
            "{prefix:>22} {bar:25} {pos:>9}/{len:9} {msg} [{elapsed_precise} < {eta_precise}]",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    b.set_prefix(job.id());
    b
}

/// How `run_jobs` runs.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Threads per job (`--threads`); `None`: see `plan`.
    pub threads: Option<usize>,
    /// Start the jobs afresh: their results so far (and their archived
    /// copies) are replaced (`--restart`).
    pub restart: bool,
}

/// How many jobs run at once, and on how many threads each: `parallel_jobs`
/// (at most one per job) and `threads` (`--threads`, else `threads_per_job`),
/// or else the cores shared among them (`docs/bench/scaling.md` measures
/// the choice).
pub fn plan(
    cfg: &ExperimentConfig,
    jobs: usize,
    threads: Option<usize>,
    cores: usize,
) -> (usize, usize) {
    let workers = cfg.parallel_jobs.min(jobs).max(1);
    let threads = threads
        .or(cfg.threads_per_job)
        .unwrap_or_else(|| (cores / workers).max(1));
    (workers, threads)
}

/// The cores this process may run on (its affinity mask: a Slurm task's
/// allocation, a container's limit).
pub fn available_cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Refuses to start `jobs` if, as many at once as `plan` runs, they need
/// more memory than the machine has available.
pub fn check_memory(cfg: &ExperimentConfig, jobs: &[Job], options: &RunOptions) -> Result<()> {
    let (workers, _) = plan(cfg, jobs.len(), options.threads, available_cores());
    match super::checks::available_memory() {
        Some(available) => super::checks::fits_memory(cfg, jobs, workers, available),
        None => Ok(()),
    }
}

/// Runs the given jobs, `parallel_jobs` at a time (on `threads` each, see
/// `plan`); each resumes from its checkpoint and a finished job is not
/// redone.
pub fn run_jobs(
    cfg: &ExperimentConfig,
    jobs: &[Job],
    options: &RunOptions,
) -> Result<Vec<FinalRecord>> {
    let (workers, threads) = plan(cfg, jobs.len(), options.threads, available_cores());
    let dir = cfg.experiment_dir();
    std::fs::create_dir_all(&dir).map_err(|e| ExperimentError::at(&dir, e))?;
    let resolved = serde_yaml_ng::to_string(cfg).map_err(ExperimentError::internal)?;
    crate::io::write_atomic(&dir.join("experiment.yaml"), resolved.as_bytes())
        .map_err(|e| ExperimentError::at(&dir.join("experiment.yaml"), e))?;
    let multi = MultiProgress::new();
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<FinalRecord>>>> =
        Mutex::new((0..jobs.len()).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::SeqCst);
                if i >= jobs.len() {
                    break;
                }
                let b = bar(&multi, &jobs[i], cfg.total_steps_for(jobs[i].algorithm));
                // Each job's learner splits its work on a pool of its own.
                let r = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .map_err(|e| ExperimentError::Invalid(format!("thread pool: {e}")))
                    .and_then(|pool| {
                        pool.install(|| run_job(cfg, jobs[i], threads, options.restart, &b))
                    });
                match &r {
                    Ok(rec) => b.finish_with_message(format!(
                        "done: eval return {:.1}, {:.2} m/s, {} steps{}",
                        rec.evaluation.episode_return,
                        rec.evaluation.speed,
                        rec.evaluation.length,
                        if rec.evaluation.fell { ", fell" } else { "" }
                    )),
                    Err(e) => b.abandon_with_message(format!("failed: {e}")),
                }
                results.lock().unwrap_or_else(|p| p.into_inner())[i] = Some(r);
            });
        }
    });
    let mut out = Vec::new();
    let mut errors = Vec::new();
    for (job, r) in jobs
        .iter()
        .zip(results.into_inner().unwrap_or_else(|p| p.into_inner()))
    {
        match r {
            Some(Ok(rec)) => out.push(rec),
            Some(Err(e)) => errors.push(format!("{}: {e}", job.id())),
            None => errors.push(format!("{}: did not run", job.id())),
        }
    }
    if errors.is_empty() {
        Ok(out)
    } else {
        Err(ExperimentError::Jobs(errors))
    }
}

/// Finds a job by its id (`algorithm/seedK`) or its index in `--list`.
pub fn find_job(cfg: &ExperimentConfig, id: &str) -> Result<Job> {
    let jobs = cfg.jobs();
    if let Ok(i) = id.parse::<usize>() {
        return jobs.get(i).copied().ok_or_else(|| {
            ExperimentError::Invalid(format!("job index {i} out of range (0..{})", jobs.len()))
        });
    }
    jobs.iter().find(|j| j.id() == id).copied().ok_or_else(|| {
        ExperimentError::Invalid(format!(
            "no job '{id}'; jobs: {}",
            jobs.iter().map(|j| j.id()).collect::<Vec<_>>().join(", ")
        ))
    })
}

/// A SLURM job-array script: one array task per job, each running the
/// built binary (cargo's lock would serialise `cargo run` in every task).
pub fn slurm_script(cfg: &ExperimentConfig, file: &Path) -> String {
    let n = cfg.jobs().len();
    format!(
        "#!/bin/bash\n\
         # gaitlab experiment {file}: {n} jobs (see `gaitlab experiment {file} --list`).\n\
         # Submit from the project directory after `cargo build --release`\n\
         # (or set GAITLAB to an installed gaitlab).\n\
         #SBATCH --job-name=gaitlab-{name}\n\
         #SBATCH --array=0-{last}\n\
         #SBATCH --cpus-per-task=1\n\
         #SBATCH --mem=4G\n\
         #SBATCH --time=48:00:00\n\
         #SBATCH --requeue\n\
         set -euo pipefail\n\
         GAITLAB=${{GAITLAB:-./target/release/gaitlab}}\n\
         [ -x \"$GAITLAB\" ] || {{ echo \"$GAITLAB not found: run cargo build --release first\" >&2; exit 1; }}\n\
         # Each task runs one job; a requeued task resumes from its checkpoint.\n\
         \"$GAITLAB\" experiment {file} --job \"$SLURM_ARRAY_TASK_ID\"\n\
         # When all tasks are done: \"$GAITLAB\" tables {dir}\n",
        file = file.display(),
        name = cfg.name,
        last = n.saturating_sub(1),
        dir = cfg.experiment_dir().display(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cfg(extra: &str) -> ExperimentConfig {
        serde_yaml_ng::from_str(&format!(
            "name: t\nalgorithms: [ppo]\nseeds: [1]\ntotal_steps: 10\neval_every: 5\n\
             checkpoint_every: 5\nparallel_jobs: 2\n{extra}"
        ))
        .unwrap()
    }

    #[test]
    fn a_job_alone_gets_every_core_and_jobs_side_by_side_share_them() {
        assert_eq!(plan(&cfg(""), 1, None, 2), (1, 2), "alone: both cores");
        assert_eq!(
            plan(&cfg(""), 8, None, 2),
            (2, 1),
            "two jobs, one core each"
        );
        assert_eq!(plan(&cfg(""), 8, None, 1), (2, 1), "never zero threads");
        assert_eq!(plan(&cfg("threads_per_job: 3"), 8, None, 2), (2, 3));
        assert_eq!(
            plan(&cfg("threads_per_job: 3"), 8, Some(1), 2),
            (2, 1),
            "--threads wins"
        );
    }
}
