//! `gaitlab experiment FILE`: the algorithm x seed jobs in parallel, a
//! progress bar per job; `--list`, `--job ID` and `--emit slurm` for running
//! beyond one machine.

use super::error::{ExperimentError, Result};
use super::stop::stop_requested;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use indicatif::{MultiProgress, ProgressBar, ProgressStyle};

use super::config::ExperimentConfig;
use super::job_dir::FinalRecord;
use super::job_dir::Job;
use super::trainer::run_job;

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

/// Seconds between two plain progress lines of a job off a terminal.
pub const PLAIN_EVERY_S: u64 = 30;

/// A job's progress: its bar on a terminal; when stderr is not one (a log
/// file, a Slurm task), where the bars draw nothing, a plain line on stderr
/// at the first update, every `PLAIN_EVERY_S` seconds and at the end: the
/// job, its learner steps, the steps per second of this process, the time
/// left at that rate, and the bar's message (the training episodes, the
/// last held-out evaluation).
pub struct JobProgress {
    bar: ProgressBar,
    id: String,
    total: u64,
    plain: Option<Mutex<PlainState>>,
}

struct PlainState {
    started: std::time::Instant,
    first_steps: Option<u64>,
    last_line: Option<std::time::Instant>,
}

impl JobProgress {
    fn new(bar: ProgressBar, job: &Job, total: u64) -> Self {
        use std::io::IsTerminal as _;
        let plain = (!std::io::stderr().is_terminal()).then(|| {
            Mutex::new(PlainState {
                started: std::time::Instant::now(),
                first_steps: None,
                last_line: None,
            })
        });
        Self {
            bar,
            id: job.id(),
            total,
            plain,
        }
    }

    /// The plain line of a job off a terminal (nothing on one).
    fn line(&self, text: &str) {
        if self.plain.is_some() {
            eprintln!("{}: {text}", self.id);
        }
    }

    /// A message on the bar and, off a terminal, a plain line.
    fn message(&self, text: &str) {
        self.line(text);
        self.bar.set_message(text.to_string());
    }

    fn finish(&self, message: String) {
        self.line(&message);
        self.bar.finish_with_message(message);
    }

    fn abandon(&self, message: String) {
        self.line(&message);
        self.bar.abandon_with_message(message);
    }
}

impl super::trainer::Progress for JobProgress {
    fn update(&self, learner_steps: u64, message: String) {
        if let Some(plain) = &self.plain {
            let mut p = plain.lock().unwrap_or_else(|e| e.into_inner());
            let now = std::time::Instant::now();
            let first = *p.first_steps.get_or_insert(learner_steps);
            let due = p
                .last_line
                .is_none_or(|t| now.duration_since(t).as_secs() >= PLAIN_EVERY_S);
            if due {
                p.last_line = Some(now);
                let seconds = now.duration_since(p.started).as_secs_f64();
                let rate = (learner_steps - first) as f64 / seconds.max(1e-9);
                let eta = if rate > 0.0 {
                    let left = self.total.saturating_sub(learner_steps) as f64 / rate;
                    format!("{:.0} min", left / 60.0)
                } else {
                    "unknown".into()
                };
                eprintln!(
                    "{}: {learner_steps}/{} learner steps, {rate:.0} steps/s, ETA {eta}; {}",
                    self.id,
                    self.total,
                    message.split_whitespace().collect::<Vec<_>>().join(" ")
                );
            }
        }
        self.bar.set_position(learner_steps);
        self.bar.set_message(message);
    }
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
    // Before experiment.yaml is rewritten with these settings (readers of
    // finished jobs take their environment from it): a job that another
    // process runs, or that ran with other settings, refuses the run here.
    if !options.restart {
        check_existing(cfg, jobs, &dir)?;
    }
    write_settings(cfg, &dir, threads)?;
    let multi = MultiProgress::new();
    let queue = JobQueue::new(jobs, &dir);
    let results: Mutex<Vec<Option<Result<FinalRecord>>>> =
        Mutex::new((0..jobs.len()).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| {
                while let Some((i, held)) = queue.take() {
                    let total = cfg.total_steps_for(jobs[i].algorithm);
                    let b = JobProgress::new(bar(&multi, &jobs[i], total), &jobs[i], total);
                    let r = run_one(cfg, jobs[i], held, threads, options, &b);
                    match &r {
                        Ok(rec) => b.finish(done_message(rec)),
                        Err(e) => b.abandon(format!("failed: {e}")),
                    }
                    results.lock().unwrap_or_else(|p| p.into_inner())[i] = Some(r);
                }
            });
        }
    });
    collect(
        jobs,
        results.into_inner().unwrap_or_else(|p| p.into_inner()),
    )
}

/// Refuses jobs whose directories ran with other settings (or, held by
/// another process, are waited for later: their settings are checked all the
/// same).
fn check_existing(cfg: &ExperimentConfig, jobs: &[Job], dir: &Path) -> Result<()> {
    for job in jobs {
        let job_dir = job.dir(dir);
        if job_dir.is_dir() {
            match super::guard::lock(&job_dir) {
                // Under the lock: a checkpoint temporary a killed run
                // left is freed before anything new is written (on a
                // full disk, it is what lets the run resume).
                Ok(_lock) => super::trainer::recover_job_dir(&job_dir)?,
                Err(ExperimentError::Held { .. }) => {}
                Err(e) => return Err(e),
            }
            super::guard::compare_config(cfg, *job, &job_dir)?;
        }
    }
    Ok(())
}

/// Creates the experiment directory, frees temporaries a killed run left in
/// it, and writes `experiment.yaml`: the settings, headed by what ran them (a
/// comment: the file reads back as the same settings).
fn write_settings(cfg: &ExperimentConfig, dir: &Path, threads: usize) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| ExperimentError::at(dir, e))?;
    for own in [dir.to_path_buf(), dir.join("tables"), dir.join("figures")] {
        crate::io::remove_old_temporaries(&own).map_err(|e| ExperimentError::at(&own, e))?;
    }
    let resolved = format!(
        "# {}\n{}",
        crate::provenance::Provenance::current(threads).line(),
        serde_yaml_ng::to_string(cfg).map_err(ExperimentError::internal)?
    );
    let file = dir.join(crate::experiment::job_dir::EXPERIMENT_FILE);
    crate::io::write_atomic(&file, resolved.as_bytes()).map_err(|e| ExperimentError::at(&file, e))
}

/// The jobs in turn for the workers. Jobs another process holds (a second
/// `gaitlab experiment` on the same directory) go last, and are waited for:
/// each is then finished, and its record joins the tables.
struct JobQueue<'a> {
    jobs: &'a [Job],
    dir: &'a Path,
    next: AtomicUsize,
    deferred: Mutex<std::collections::VecDeque<usize>>,
}

impl<'a> JobQueue<'a> {
    fn new(jobs: &'a [Job], dir: &'a Path) -> Self {
        Self {
            jobs,
            dir,
            next: AtomicUsize::new(0),
            deferred: Mutex::new(Default::default()),
        }
    }

    /// The next job's index, and whether another process held it; `None`
    /// when none is left or a stop was requested.
    fn take(&self) -> Option<(usize, bool)> {
        if stop_requested() {
            return None;
        }
        loop {
            let i = self.next.fetch_add(1, Ordering::SeqCst);
            if i >= self.jobs.len() {
                break;
            }
            let job_dir = self.jobs[i].dir(self.dir);
            if job_dir.is_dir()
                && matches!(
                    super::guard::lock(&job_dir),
                    Err(ExperimentError::Held { .. })
                )
            {
                self.deferred
                    .lock()
                    .unwrap_or_else(|p| p.into_inner())
                    .push_back(i);
                continue;
            }
            return Some((i, false));
        }
        let i = self
            .deferred
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .pop_front()?;
        Some((i, true))
    }
}

/// One job on a thread pool of its own (its learner splits its work on it);
/// a job another process held is waited for first.
fn run_one(
    cfg: &ExperimentConfig,
    job: Job,
    held: bool,
    threads: usize,
    options: &RunOptions,
    b: &JobProgress,
) -> Result<FinalRecord> {
    let dir = cfg.experiment_dir();
    let run = || loop {
        if held {
            let job_dir = job.dir(&dir);
            let waited = super::guard::lock_waiting(&job_dir, &|holder| {
                b.message(&format!("waiting: another process runs it ({holder})"))
            });
            drop(waited?);
        }
        match run_job(cfg, job, threads, options.restart, b) {
            Err(ExperimentError::Held { .. }) if held => continue,
            other => return other,
        }
    };
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| ExperimentError::Invalid(format!("thread pool: {e}")))
        .and_then(|pool| pool.install(run))
}

/// A finished job's last line: its held-out figures.
fn done_message(rec: &FinalRecord) -> String {
    let h = &rec.held_out;
    let trot = h
        .trot_success_rate
        .map_or(String::new(), |t| format!(", trot success {t:.2}"));
    format!(
        "done: held-out success {:.2}{trot} of {} starts, {:.2} m/s, return {:.1}",
        h.success_rate, h.episodes, h.mean_speed, h.mean_return
    )
}

/// The records in job order, or every job's error.
fn collect(jobs: &[Job], results: Vec<Option<Result<FinalRecord>>>) -> Result<Vec<FinalRecord>> {
    let mut out = Vec::new();
    let mut errors = Vec::new();
    for (job, r) in jobs.iter().zip(results) {
        match r {
            Some(Ok(rec)) => out.push(rec),
            Some(Err(e)) => errors.push(format!("{}: {e}", job.id())),
            None if stop_requested() => errors.push(format!(
                "{}: stopped on a signal before it started",
                job.id()
            )),
            None => errors.push(format!("{}: did not run", job.id())),
        }
    }
    if errors.is_empty() {
        Ok(out)
    } else if stop_requested() && errors.iter().all(|e| e.contains("stopped on a signal")) {
        Err(ExperimentError::Stopped(errors.join("; ")))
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

/// What the Slurm script plans each task for: memory, time and the lead
/// of the pre-timeout signal.
#[derive(Debug, Clone, PartialEq)]
pub struct SlurmPlan {
    /// MiB: the largest job's estimate (`checks::job_bytes`) x 1.5.
    pub mem_mib: u64,
    /// Seconds: the longest job at its learner's slowest measured rate
    /// (`Registration::steps_per_second`) x 1.5, plus 10 minutes.
    pub time_s: u64,
    /// Seconds before the limit that Slurm signals the task: one
    /// checkpoint interval at the slowest rate x 1.5, plus 2 minutes, so
    /// that every job reaches its next checkpoint before the kill.
    pub signal_lead_s: u64,
}

pub fn slurm_plan(cfg: &ExperimentConfig) -> SlurmPlan {
    let jobs = cfg.jobs();
    let rate = |j: &Job| j.algorithm.learner().steps_per_second.max(1.0);
    let mem = jobs
        .iter()
        .map(|j| super::checks::job_bytes(cfg, j.algorithm))
        .max()
        .unwrap_or(0);
    let longest = jobs
        .iter()
        .map(|j| cfg.total_steps_for(j.algorithm) as f64 / rate(j))
        .fold(0.0, f64::max);
    let interval = jobs
        .iter()
        .map(|j| cfg.checkpoint_every as f64 / rate(j))
        .fold(0.0, f64::max);
    SlurmPlan {
        mem_mib: (mem as f64 * 1.5 / (1u64 << 20) as f64).ceil() as u64,
        time_s: (longest * 1.5) as u64 + 600,
        signal_lead_s: (interval * 1.5) as u64 + 120,
    }
}

fn hms(s: u64) -> String {
    format!("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60)
}

/// A SLURM job-array script: one array task per job, each running the
/// built binary (cargo's lock would serialise `cargo run` in every task).
/// Slurm signals each task `--signal` ahead of its time limit; the job then
/// runs on to its next checkpoint, writes it and exits 75, and the task
/// requeues itself, to resume from there with the numbers of a run never
/// stopped.
pub fn slurm_script(cfg: &ExperimentConfig, file: &Path) -> String {
    let n = cfg.jobs().len();
    let plan = slurm_plan(cfg);
    let dir = cfg.experiment_dir();
    format!(
        "#!/bin/bash\n\
         # gaitlab experiment {file}: {n} jobs (see `gaitlab experiment {file} --list`).\n\
         # Submit from the project directory after `cargo build --release`\n\
         # (or set GAITLAB to an installed gaitlab), the tables after every task:\n\
         #   jid=$(sbatch --parsable {dir}/{name}.slurm)\n\
         #   sbatch --dependency=afterok:$jid {dir}/{name}.tables.slurm\n\
         # --mem: the largest job's estimate x 1.5; --time: the longest job at its\n\
         # learner's slowest measured rate x 1.5 + 10 min; --signal: a checkpoint\n\
         # interval at that rate x 1.5 + 2 min before the limit.\n\
         #SBATCH --job-name=gaitlab-{name}\n\
         #SBATCH --array=0-{last}\n\
         #SBATCH --cpus-per-task=1\n\
         #SBATCH --mem={mem}M\n\
         #SBATCH --time={time}\n\
         #SBATCH --signal=B:USR1@{lead}\n\
         #SBATCH --output={dir}/slurm/%A_%a.out\n\
         #SBATCH --error={dir}/slurm/%A_%a.err\n\
         #SBATCH --open-mode=append\n\
         #SBATCH --requeue\n\
         set -uo pipefail\n\
         GAITLAB=${{GAITLAB:-./target/release/gaitlab}}\n\
         [ -x \"$GAITLAB\" ] || {{ echo \"$GAITLAB not found: run cargo build --release first\" >&2; exit 1; }}\n\
         # Each task runs one job; a requeued task resumes from its checkpoint.\n\
         \"$GAITLAB\" experiment {file} --job \"$SLURM_ARRAY_TASK_ID\" --threads 1 &\n\
         pid=$!\n\
         # Slurm's pre-timeout signal reaches this shell (B:): pass it on.\n\
         trap 'kill -USR1 $pid 2>/dev/null' USR1\n\
         wait $pid; rc=$?\n\
         while [ $rc -gt 128 ] && kill -0 $pid 2>/dev/null; do wait $pid; rc=$?; done\n\
         if [ $rc -eq {stopped} ]; then\n\
         \x20 echo \"gaitlab stopped at a checkpoint; requeueing task $SLURM_ARRAY_TASK_ID\" >&2\n\
         \x20 scontrol requeue \"$SLURM_JOB_ID\"\n\
         \x20 exit 0\n\
         fi\n\
         exit $rc\n",
        file = file.display(),
        name = cfg.name,
        last = n.saturating_sub(1),
        dir = dir.display(),
        mem = plan.mem_mib,
        time = hms(plan.time_s),
        lead = plan.signal_lead_s,
        stopped = super::error::STOPPED_EXIT_CODE,
    )
}

/// The job that writes the tables and the report once every array task
/// has succeeded (`sbatch --dependency=afterok:JOBID`).
pub fn slurm_tables_script(cfg: &ExperimentConfig) -> String {
    let dir = cfg.experiment_dir();
    format!(
        "#!/bin/bash\n\
         # The tables and report of {name}, after every task of {name}.slurm:\n\
         #   sbatch --dependency=afterok:JOBID {dir}/{name}.tables.slurm\n\
         #SBATCH --job-name=gaitlab-{name}-tables\n\
         #SBATCH --cpus-per-task=1\n\
         #SBATCH --mem=2G\n\
         #SBATCH --time=1:00:00\n\
         #SBATCH --output={dir}/slurm/tables_%j.out\n\
         #SBATCH --error={dir}/slurm/tables_%j.err\n\
         set -euo pipefail\n\
         GAITLAB=${{GAITLAB:-./target/release/gaitlab}}\n\
         \"$GAITLAB\" tables {dir}\n\
         \"$GAITLAB\" report {dir}\n",
        name = cfg.name,
        dir = dir.display(),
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
