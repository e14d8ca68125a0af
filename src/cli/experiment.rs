use std::path::{Path, PathBuf};

use gaitlab::experiment::{runner, ExperimentConfig, ExperimentError, Job};

#[derive(clap::Args)]
pub struct Args {
    file: PathBuf,
    /// Print the job ids and exit.
    #[arg(long)]
    list: bool,
    /// Run only this job (an id from --list, or its index).
    #[arg(long)]
    job: Option<String>,
    /// Threads per job (default: the experiment file's threads_per_job,
    /// else the cores shared among the jobs running at once).
    #[arg(long, value_parser = super::at_least_one)]
    threads: Option<usize>,
    /// Start the selected jobs afresh, deleting their results so far
    /// (needed after changing settings that decide a job's numbers).
    #[arg(long)]
    restart: bool,
    /// Write a cluster script instead of running (`slurm`).
    #[arg(long, value_parser = ["slurm"])]
    emit: Option<String>,
}

impl Args {
    pub fn run(self) -> anyhow::Result<()> {
        let cfg = ExperimentConfig::from_file(&self.file)?;
        if self.list {
            for (i, j) in cfg.jobs().iter().enumerate() {
                println!("{i}\t{}", j.id());
            }
            return Ok(());
        }
        if self.emit.is_some() {
            return emit_slurm(&cfg, &self.file);
        }
        let jobs = match &self.job {
            Some(id) => vec![runner::find_job(&cfg, id)?],
            None => cfg.jobs(),
        };
        let options = runner::RunOptions {
            threads: self.threads,
            restart: self.restart,
        };
        runner::check_memory(&cfg, &jobs, &options)
            .map_err(|e| anyhow::anyhow!("experiment file {}: {e}", self.file.display()))?;
        gaitlab::experiment::stop::stop_on_signals()
            .map_err(|e| anyhow::anyhow!("cannot install the stop signals: {e}"))?;
        match runner::run_jobs(&cfg, &jobs, &options) {
            Err(ExperimentError::Stopped(why)) => {
                eprintln!("gaitlab: stopped on a signal at a checkpoint ({why}); rerun to resume");
                std::process::exit(gaitlab::experiment::error::STOPPED_EXIT_CODE.into());
            }
            other => other?,
        };
        if self.job.is_none() {
            tables_and_figures(&cfg)?;
        }
        Ok(())
    }
}

/// The experiment's Slurm scripts: its job array and the tables after it.
fn emit_slurm(cfg: &ExperimentConfig, file: &Path) -> anyhow::Result<()> {
    // Slurm opens --output before the script runs: the directory first.
    let logs = cfg.experiment_dir().join("slurm");
    gaitlab::io::create_dir(&logs).map_err(|e| anyhow::anyhow!("{}: {e}", logs.display()))?;
    let dir = cfg.experiment_dir();
    for (path, text) in [
        (
            dir.join(format!("{}.slurm", cfg.name)),
            runner::slurm_script(cfg, file),
        ),
        (
            dir.join(format!("{}.tables.slurm", cfg.name)),
            runner::slurm_tables_script(cfg),
        ),
    ] {
        gaitlab::io::write_atomic(&path, text.as_bytes()).map_err(anyhow::Error::msg)?;
        super::print_written(&[path]);
    }
    Ok(())
}

/// The tables, and Fig. 5: the first seed of each algorithm, walking.
fn tables_and_figures(cfg: &ExperimentConfig) -> anyhow::Result<()> {
    let dir = cfg.experiment_dir();
    super::print_written(&gaitlab::results::tables::write_all(&dir)?);
    for alg in &cfg.algorithms {
        let job = Job {
            algorithm: *alg,
            seed: cfg.seeds[0],
        };
        let out = dir.join("figures").join(format!("fig5_{}", alg.name()));
        super::print_written(&gaitlab::results::render::render(
            &job.dir(&dir),
            Some(&out),
        )?);
    }
    Ok(())
}
