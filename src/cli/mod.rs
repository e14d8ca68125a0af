//! The gaitlab command line: one module per command, each a
//! `#[derive(clap::Args)]` struct and its `run`; this file only names them.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use gaitlab::robot::SimSetup;

mod bench;
mod compare;
mod crosscheck;
mod evaluate;
mod experiment;
mod export;
mod ftg;
mod render;
mod report;
mod rescore;
mod sensitivity;
mod sim;
mod tables;
mod transfer;
mod verify;

#[derive(Parser)]
#[command(
    name = "gaitlab",
    version = gaitlab::provenance::VERSION,
    about = "Quadruped gait learning reproduction on Bullet"
)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate the A1 on a scenario or a targets CSV; write one CSV row per
    /// control step and print a one-line JSON summary.
    Sim(sim::Args),
    /// Cross-check against pybullet: the same URDF, settings and targets on
    /// both sides; writes a Markdown report, a JSON summary and a plot.
    Crosscheck(crosscheck::Args),
    /// The evolution strategy alone on the foot trajectory generator (zero
    /// residual): writes the best FTG (YAML), the ES log and a plot of the
    /// four foot trajectories in the body xOz plane.
    Ftg(ftg::Args),
    /// Run an experiment file: the algorithm x seed jobs in parallel, each
    /// resuming from its checkpoint; finished jobs are not redone. Then the
    /// tables and figures.
    Experiment(experiment::Args),
    /// Regenerate the tables and figures of an experiment from its stored results.
    Tables(tables::Args),
    /// Tests arms of different experiments against each other, each pair
    /// on one held-out protocol (the runs' `evaluation` sections equal),
    /// read at the final evaluation or at a learner-step count: the
    /// comparisons file's OUT.md and OUT.csv.
    Compare(compare::Args),
    /// One self-contained page (DIR/index.html) with an experiment's
    /// tables, figures and the 3-D render of each arm's best seed (rendered
    /// first where missing).
    Report(report::Args),
    /// The final policies of an experiment (RUN_DIR) in the worlds of a
    /// sensitivity file, without retraining; tables of success and gait
    /// per arm and variant, and which comparisons survive.
    Sensitivity(sensitivity::Args),
    /// Animated GIF and side, rear and top snapshots of a trained policy
    /// walking (a job directory or its final_policy checkpoint).
    Render(render::Args),
    /// Writes a finished job's policy as a NumPy archive (.npz) that acts
    /// without gaitlab: the actor, the observation normaliser, the
    /// generator and the leg geometry, the pose and residual bound, and 64
    /// steps of an episode with gaitlab's own actions to check a reader
    /// against (python/gaitlab/policy.py is the reference reader).
    Export(export::Args),
    /// Evaluates a stored final policy (and its FTG) on held-out starts of
    /// your choosing: writes the per-episode records (episodes.csv) and a
    /// summary (summary.json), and prints the summary as one JSON line.
    Evaluate(evaluate::Args),
    /// Re-evaluates every finished job's final policy on its own held-out
    /// protocol (no training) and adds what newer versions record (each
    /// episode's gait, trot success, the footfalls), after checking that the
    /// evaluation reproduces every recorded number; a job that does not is
    /// named and left as it was.
    Rescore(rescore::Args),
    /// Plays a finished run's walking policies (held-out success >= 1/2) in
    /// MetaGym's real A1GymEnv (tests/metagym/play.py) and in gaitlab's env
    /// from the same starts (the held-out starts' headings: MetaGym's reset
    /// takes nothing else), and tabulates success, trot success and speed
    /// side by side: OUT/transfer.{md,csv}, each policy's episodes under
    /// OUT/ALG/seedK. Policies already recorded are not run again.
    Transfer(transfer::Args),
    /// Checks a results tree: every run directory under DIR, each job's
    /// final policy against its manifest and its arm's learner, its stored
    /// settings and robot files against experiment.yaml and the files on
    /// disk. Prints what is inconsistent and exits 1 if anything is.
    Verify(verify::Args),
    /// Benchmarks.
    Bench(bench::Args),
}

impl Cli {
    pub fn run(self) -> anyhow::Result<ExitCode> {
        let done = |r: anyhow::Result<()>| r.map(|()| ExitCode::SUCCESS);
        match self.command {
            Command::Sim(a) => done(a.run()),
            Command::Crosscheck(a) => done(a.run()),
            Command::Ftg(a) => done(a.run()),
            Command::Experiment(a) => done(a.run()),
            Command::Tables(a) => done(a.run()),
            Command::Compare(a) => done(a.run()),
            Command::Report(a) => done(a.run()),
            Command::Sensitivity(a) => done(a.run()),
            Command::Render(a) => done(a.run()),
            Command::Export(a) => done(a.run()),
            Command::Evaluate(a) => done(a.run()),
            Command::Rescore(a) => done(a.run()),
            Command::Transfer(a) => done(a.run()),
            Command::Verify(a) => a.run(),
            Command::Bench(a) => done(a.run()),
        }
    }
}

/// Prints each file written, one `wrote PATH` line each.
fn print_written(files: &[PathBuf]) {
    for f in files {
        println!("wrote {}", f.display());
    }
}

/// A settings file (YAML, `SimSetup`), or the paper's world.
fn load_setup(path: Option<&Path>) -> anyhow::Result<SimSetup> {
    match path {
        Some(path) => SimSetup::from_yaml_file(path).map_err(anyhow::Error::msg),
        None => Ok(SimSetup::default()),
    }
}

/// A count of at least 1 (clap's ranges are for u64; these are usize); a
/// clap value parser, whose message clap prints after the flag.
fn at_least_one(text: &str) -> Result<usize, String> {
    match text.parse::<usize>() {
        Ok(0) => Err("must be at least 1".into()),
        Ok(n) => Ok(n),
        Err(e) => Err(e.to_string()),
    }
}
