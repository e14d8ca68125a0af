//! The gaitlab command line.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};

use gaitlab::robot::run::{run_drive, summarize, write_trajectory_csv};
use gaitlab::robot::scenario::{self, Drive};
use gaitlab::robot::{QuadrupedSim, SimSetup};

#[derive(Parser)]
#[command(
    name = "gaitlab",
    version = gaitlab::provenance::VERSION,
    about = "Quadruped gait learning reproduction on Bullet"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// `gaitlab export --format`.
#[derive(Clone, Copy, Debug, ValueEnum)]
enum ExportFormat {
    Npz,
    Onnx,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum Scenario {
    /// Hold the default pose from the default start height.
    Stand,
    /// Open-loop diagonal trot of joint targets.
    Trot,
    /// Drop from 0.4 m and settle under the PD toward the default pose.
    Drop,
    /// Zero torque: the robot collapses.
    Collapse,
    /// Smooth random joint targets from --seed.
    Random,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate the A1 on a scenario or a targets CSV; write one CSV row per
    /// control step and print a one-line JSON summary.
    Sim {
        #[arg(long, value_enum, default_value = "trot")]
        scenario: Scenario,
        /// Replay joint targets (one row per control step, 12 columns in
        /// motor order) instead of a scenario.
        #[arg(long)]
        targets: Option<PathBuf>,
        /// Engine, motor and start settings (YAML, `SimSetup`); the paper's by default.
        #[arg(long)]
        settings: Option<PathBuf>,
        /// Another URDF with the same joint names.
        #[arg(long)]
        urdf: Option<PathBuf>,
        #[arg(long)]
        substeps: Option<u32>,
        /// Simulation time step, s.
        #[arg(long)]
        dt: Option<f64>,
        /// Control steps for a scenario.
        #[arg(long, default_value_t = 300)]
        steps: usize,
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Trajectory CSV to write.
        #[arg(long, default_value = "results/sim/trajectory.csv")]
        out: PathBuf,
        /// Also write the scenario's joint targets to this CSV.
        #[arg(long)]
        write_targets: Option<PathBuf>,
    },
    /// Cross-check against pybullet: the same URDF, settings and targets on
    /// both sides; writes a Markdown report, a JSON summary and a plot.
    Crosscheck {
        /// Base settings (YAML, `SimSetup`); the paper's by default.
        #[arg(long)]
        settings: Option<PathBuf>,
        /// Output directory.
        #[arg(long, default_value = "results/crosscheck")]
        out: PathBuf,
        /// Seed of the random target sequence.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Python with pybullet installed.
        #[arg(long, default_value = "python3")]
        python: String,
        /// Also run gaitlab against MetaGym's real A1 env (metagym from the
        /// package index) in both of its worlds, `experiments/sim/metagym.yaml`
        /// and `experiments/sim/etgrl_train.yaml`: the sim layer (joint
        /// targets) and the env layer (policy actions through A1GymEnv with
        /// the ETG wrapper against the `etgrl` env layer).
        #[arg(long)]
        metagym: bool,
    },
    /// The evolution strategy alone on the foot trajectory generator (zero
    /// residual): writes the best FTG (YAML), the ES log and a plot of the
    /// four foot trajectories in the body xOz plane.
    Ftg {
        #[arg(long, default_value_t = 10, value_parser = at_least_one)]
        iterations: usize,
        /// Samples per iteration (the paper: 50).
        #[arg(long, default_value_t = 50, value_parser = at_least_one)]
        population: usize,
        /// Control steps per evaluation episode (the paper: 600).
        #[arg(long, default_value_t = 600, value_parser = at_least_one)]
        episode_steps: usize,
        #[arg(long, default_value_t = 2, value_parser = at_least_one)]
        threads: usize,
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// The world and robot (YAML, `SimSetup`, e.g. `profile: metagym`
        /// and `robot: assets/aliengo/robot.yaml`); the paper's by default.
        #[arg(long)]
        settings: Option<PathBuf>,
        #[arg(long, default_value = "results/ftg")]
        out: PathBuf,
    },
    /// Run an experiment file: the algorithm x seed jobs in parallel, each
    /// resuming from its checkpoint; finished jobs are not redone. Then the
    /// tables and figures.
    Experiment {
        file: PathBuf,
        /// Print the job ids and exit.
        #[arg(long)]
        list: bool,
        /// Run only this job (an id from --list, or its index).
        #[arg(long)]
        job: Option<String>,
        /// Threads per job (default: the experiment file's threads_per_job,
        /// else the cores shared among the jobs running at once).
        #[arg(long)]
        threads: Option<usize>,
        /// Start the selected jobs afresh, deleting their results so far
        /// (needed after changing settings that decide a job's numbers).
        #[arg(long)]
        restart: bool,
        /// Write a cluster script instead of running (`slurm`).
        #[arg(long)]
        emit: Option<String>,
    },
    /// Regenerate the tables and figures of an experiment from its stored results.
    Tables { dir: PathBuf },
    /// One self-contained page (DIR/index.html) with an experiment's
    /// tables, figures and the 3-D render of each arm's best seed (rendered
    /// first where missing).
    Report {
        dir: PathBuf,
        /// Default: DIR/index.html.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// The final policies of an experiment (RUN_DIR) in the worlds of a
    /// sensitivity file, without retraining; tables of success and gait
    /// per arm and variant, and which comparisons survive.
    Sensitivity {
        run_dir: PathBuf,
        #[arg(long, default_value = gaitlab::results::sensitivity::DEFAULT_FILE)]
        file: PathBuf,
        /// Default: RUN_DIR/sensitivity.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Animated GIF and side, rear and top snapshots of a trained policy
    /// walking (a job directory or its final_policy checkpoint).
    Render {
        checkpoint: PathBuf,
        #[arg(long)]
        out: Option<PathBuf>,
        /// Also the episode as walk.mp4, every control step a frame (needs
        /// ffmpeg).
        #[arg(long)]
        mp4: bool,
    },
    /// Writes a finished job's policy as a NumPy archive (.npz) that acts
    /// without gaitlab: the actor, the observation normaliser, the
    /// generator and the leg geometry, the pose and residual bound, and 64
    /// steps of an episode with gaitlab's own actions to check a reader
    /// against (python/gaitlab/policy.py is the reference reader).
    Export {
        /// A job directory: RUN_DIR/ALG/seedK.
        job: PathBuf,
        /// npz: everything, generator included; onnx: the network alone,
        /// raw observation to action.
        #[arg(long, value_enum, default_value_t = ExportFormat::Npz)]
        format: ExportFormat,
        /// Output file [default: JOB/policy.npz or JOB/policy.onnx].
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Evaluates a stored final policy (and its FTG) on held-out starts of
    /// your choosing: writes the per-episode records (episodes.csv) and a
    /// summary (summary.json), and prints the summary as one JSON line.
    Evaluate {
        /// A job directory: RUN_DIR/ALG/seedK.
        job: PathBuf,
        /// Number of starts, 1 to 1000 (1000 take about an hour on 2 cores)
        /// [default: the experiment's evaluation.episodes].
        #[arg(long, value_parser = evaluation_starts)]
        starts: Option<usize>,
        /// Seed of the start stream [default: the experiment's
        /// evaluation.seed, the starts its own evaluation used].
        #[arg(long)]
        seed: Option<u64>,
        /// Output directory [default: JOB/evaluate_seed<S>_n<N>].
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Re-evaluates every finished job's final policy on its own held-out
    /// protocol (no training) and adds what newer versions record (each
    /// episode's gait, trot success, the footfalls), after checking that the
    /// evaluation reproduces every recorded number; a job that does not is
    /// named and left as it was.
    Rescore {
        /// An experiment's results directory (RUN_DIR, jobs RUN_DIR/ALG/seedK).
        run_dir: PathBuf,
    },
    /// Plays a finished run's walking policies (held-out success >= 1/2) in
    /// MetaGym's real A1GymEnv (tests/metagym/play.py) and in gaitlab's env
    /// from the same starts (the held-out starts' headings: MetaGym's reset
    /// takes nothing else), and tabulates success, trot success and speed
    /// side by side: OUT/transfer.{md,csv}, each policy's episodes under
    /// OUT/ALG/seedK. Policies already recorded are not run again.
    Transfer {
        /// An experiment's results directory (RUN_DIR, jobs RUN_DIR/ALG/seedK).
        run_dir: PathBuf,
        /// Output directory [default: RUN_DIR/metagym].
        #[arg(long)]
        out: Option<PathBuf>,
        /// MetaGym's dynamics: default (A1GymEnv's, the paper's world) or
        /// etgrl_train (ETG-RL train.py's dynamic_param).
        #[arg(long, default_value = "default")]
        world: String,
        /// The Python with metagym (`bash .ci/setup` installs it).
        #[arg(long, default_value = "python3")]
        python: String,
        /// Threads for gaitlab's side [default: the cores].
        #[arg(long)]
        threads: Option<usize>,
        /// Only the first N held-out starts [default: all of them].
        #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
        starts: Option<u64>,
    },
    /// Checks a results tree: every run directory under DIR, each job's
    /// final policy against its manifest and its arm's learner, its stored
    /// settings and robot files against experiment.yaml and the files on
    /// disk. Prints what is inconsistent and exits 1 if anything is.
    Verify {
        /// A run directory (RUN_DIR) or a directory of them (docs/results).
        dir: PathBuf,
    },
    /// Benchmarks.
    Bench {
        #[command(subcommand)]
        what: BenchWhat,
    },
}

#[derive(Subcommand)]
enum BenchWhat {
    /// PPO update throughput and SAC updates/s, paper-sized networks, 1 and
    /// 2 threads (each in its own process, so that the thread count takes);
    /// with --torch, the same updates in torch in the same run, and the
    /// ratios.
    Learners {
        #[arg(long, default_value_t = 3)]
        repeats: usize,
        /// The torch reference (tests/torch/learners.py).
        #[arg(long)]
        torch: Option<PathBuf>,
        /// Python with torch installed.
        #[arg(long, default_value = "python3")]
        python: String,
        /// Also write the report here.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Internal: measure in this process only, JSON lines out.
        #[arg(long, hide = true)]
        this_process: bool,
        /// With --this-process, only this measurement: a target for perf
        /// (docs/bench/profile.sh).
        #[arg(long, hide = true, requires = "this_process",
              value_parser = clap::builder::PossibleValuesParser::new(gaitlab::bench::LEARNER_MEASUREMENTS))]
        only: Option<String>,
    },
    /// End-to-end training steps/s (updates included) of PPO and SAC on
    /// the paper's MDP, 1 and 2 threads; with --sb3, Stable-Baselines3 +
    /// pybullet on the same MDP in the same run, and the ratios.
    Train {
        /// The SB3 reference (tests/sb3/train.py).
        #[arg(long)]
        sb3: Option<PathBuf>,
        /// Python with torch, stable-baselines3, gymnasium and pybullet.
        #[arg(long, default_value = "python3")]
        python: String,
        /// Also write the report here.
        #[arg(long)]
        out: Option<PathBuf>,
        /// PPO environment steps (a multiple of 4096 is whole iterations).
        #[arg(long, default_value_t = 8192)]
        ppo_steps: u64,
        /// SAC environment steps (the first 1000 random).
        #[arg(long, default_value_t = 3500)]
        sac_steps: u64,
        /// Internal: measure in this process only, JSON lines out.
        #[arg(long, hide = true)]
        this_process: bool,
    },
    /// Peak memory of a SAC learner with a full replay buffer while it
    /// checkpoints and resumes, against copying the buffer into a tensor.
    Memory {
        /// Replay buffer rows (the sweep's buffer_size).
        #[arg(long, default_value_t = 1_000_000)]
        rows: usize,
        /// Also write the report here.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Internal: one phase in this process (save, resume, tensor).
        #[arg(long, hide = true)]
        phase: Option<String>,
        /// Internal: the phase's checkpoint directory.
        #[arg(long, hide = true)]
        dir: Option<PathBuf>,
    },
    /// How to spend the cores on an experiment's jobs: one job on one
    /// thread, one job on every core, one job per core; steps/s of each.
    Scaling {
        /// The experiment file whose settings the jobs use.
        #[arg(long, default_value = "experiments/sweep.yaml")]
        file: PathBuf,
        #[arg(long, default_value = "eeppo")]
        algorithm: String,
        /// Learner steps per job.
        #[arg(long, default_value_t = 100_000)]
        steps: u64,
        /// Also write the report here.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// The gait environment: control steps/s on one and two threads, and
    /// against pybullet's Python env loop.
    Env {
        #[arg(long, default_value_t = 8)]
        envs: usize,
        #[arg(long, default_value_t = 300)]
        steps: usize,
        #[arg(long, default_value_t = 3)]
        repeats: usize,
        #[arg(long)]
        pybullet: Option<PathBuf>,
    },
    /// A1 under the PD at the paper's settings: sim and control steps/s on one core.
    Sim {
        #[arg(long, default_value_t = 2000)]
        steps: usize,
        /// Settings (YAML, `SimSetup`); the paper's by default.
        #[arg(long)]
        settings: Option<PathBuf>,
        /// Runs per measurement; the best is reported.
        #[arg(long, default_value_t = 3)]
        repeats: usize,
        /// Also run pybullet on the same scenario in the same run (this
        /// replay script) and print the ratios.
        #[arg(long)]
        pybullet: Option<PathBuf>,
    },
}

/// `gaitlab evaluate --starts`: 1 to 1000.
fn evaluation_starts(text: &str) -> Result<usize, String> {
    match text.parse::<usize>() {
        Ok(n) if (1..=1000).contains(&n) => Ok(n),
        Ok(n) => Err(format!(
            "{n} is not in 1..=1000 (1000 starts take about an hour on 2 cores)"
        )),
        Err(e) => Err(e.to_string()),
    }
}

/// A count of at least 1 (clap's ranges are for u64; these are usize).
fn at_least_one(text: &str) -> Result<usize, String> {
    match text.parse::<usize>() {
        Ok(0) => Err("must be at least 1".into()),
        Ok(n) => Ok(n),
        Err(e) => Err(e.to_string()),
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Sim {
            scenario,
            targets,
            settings,
            urdf,
            substeps,
            dt,
            steps,
            seed,
            out,
            write_targets,
        } => cmd_sim(SimArgs {
            scenario,
            targets,
            settings,
            urdf,
            substeps,
            dt,
            steps,
            seed,
            out,
            write_targets,
        }),
        Command::Crosscheck {
            settings,
            out,
            seed,
            python,
            metagym,
        } => cmd_crosscheck(settings.as_deref(), &out, seed, python, metagym),
        Command::Ftg {
            iterations,
            population,
            episode_steps,
            threads,
            seed,
            settings,
            out,
        } => {
            let es = gaitlab::ftg::es::EsConfig {
                population,
                episode_steps,
                threads,
                ..Default::default()
            };
            ftg_es(settings.as_deref(), es, iterations, seed, &out).map(|s| {
                println!("{s}");
                println!(
                    "wrote {}/ftg.yaml, es.csv, foot_trajectories.svg/png",
                    out.display()
                );
            })
        }
        Command::Experiment {
            file,
            list,
            job,
            threads,
            restart,
            emit,
        } => cmd_experiment(
            &file,
            list,
            job.as_deref(),
            gaitlab::experiment::runner::RunOptions { threads, restart },
            emit.as_deref(),
        ),
        Command::Sensitivity { run_dir, file, out } => {
            let out = out.unwrap_or_else(|| run_dir.join("sensitivity"));
            gaitlab::results::sensitivity::run(&run_dir, &file, &out)
                .map(|files| {
                    for f in files {
                        println!("wrote {}", f.display());
                    }
                })
                .map_err(String::from)
        }
        Command::Tables { dir } => gaitlab::results::tables::write_all(&dir)
            .map(|files| {
                for f in files {
                    println!("wrote {}", f.display());
                }
            })
            .map_err(String::from),
        Command::Report { dir, out } => gaitlab::results::report::write(&dir, out.as_deref())
            .map(|f| println!("wrote {}", f.display()))
            .map_err(String::from),
        Command::Render {
            checkpoint,
            out,
            mp4,
        } => gaitlab::results::render::render_with(&checkpoint, out.as_deref(), mp4)
            .map(|files| {
                for f in files {
                    println!("wrote {}", f.display());
                }
            })
            .map_err(String::from),
        Command::Evaluate {
            job,
            starts,
            seed,
            out,
        } => gaitlab::results::render::evaluate_job(&job, starts, seed, out.as_deref())
            .map(|line| println!("{line}"))
            .map_err(String::from),
        Command::Export { job, format, out } => {
            let format = match format {
                ExportFormat::Npz => gaitlab::results::export::Format::Npz,
                ExportFormat::Onnx => gaitlab::results::export::Format::Onnx,
            };
            gaitlab::results::export::export_job(&job, out.as_deref(), format)
                .map(|f| println!("wrote {}", f.display()))
                .map_err(String::from)
        }
        Command::Verify { dir } => match gaitlab::results::verify::verify_tree(&dir) {
            Ok(report) => {
                print!("{}", report.text());
                if report.inconsistent() > 0 {
                    return ExitCode::FAILURE;
                }
                Ok(())
            }
            Err(e) => Err(e.to_string()),
        },
        Command::Rescore { run_dir } => {
            let threads = gaitlab::experiment::runner::available_cores();
            gaitlab::results::rescore_run(&run_dir, threads, &mut |r| {
                let trot = r
                    .trot_success_rate
                    .map_or("no held-out starts".to_string(), |t| {
                        format!("trot success {t:.2} of {} held-out starts", r.episodes)
                    });
                let what = if r.changed { "rescored" } else { "unchanged" };
                let sealed = if r.sealed {
                    "; final_policy sealed"
                } else {
                    ""
                };
                eprintln!("{what} {}: {trot}{sealed}", r.job.display());
            })
            .map(|_| ())
            .map_err(String::from)
        }
        Command::Transfer {
            run_dir,
            out,
            world,
            python,
            threads,
            starts,
        } => {
            let options = gaitlab::results::transfer::Options {
                python,
                world,
                threads: threads.unwrap_or_else(gaitlab::experiment::runner::available_cores),
                starts: starts.map(|n| n as usize),
                ..Default::default()
            };
            let out = out.unwrap_or_else(|| run_dir.join("metagym"));
            gaitlab::results::transfer::run(&run_dir, &out, &options)
                .map(|files| {
                    for f in files {
                        println!("wrote {}", f.display());
                    }
                })
                .map_err(String::from)
        }
        Command::Bench { what } => match what {
            BenchWhat::Learners {
                repeats,
                torch,
                python,
                out,
                this_process,
                only,
            } => {
                if this_process {
                    gaitlab::bench::measure_learners(repeats, only.as_deref())
                } else {
                    gaitlab::bench::bench_learners(
                        repeats,
                        torch.as_deref(),
                        &python,
                        out.as_deref(),
                    )
                }
            }
            BenchWhat::Train {
                sb3,
                python,
                out,
                ppo_steps,
                sac_steps,
                this_process,
            } => {
                if ppo_steps == 0 || sac_steps < 2 {
                    Err(format!(
                        "bench train: --ppo-steps must be >= 1 and --sac-steps >= 2, got {ppo_steps}, {sac_steps}"
                    ))
                } else if this_process {
                    gaitlab::bench::measure_train(ppo_steps, sac_steps, 1000.min(sac_steps / 2))
                } else {
                    gaitlab::bench::bench_train(
                        sb3.as_deref(),
                        &python,
                        out.as_deref(),
                        ppo_steps,
                        sac_steps,
                    )
                }
            }
            BenchWhat::Memory {
                rows,
                out,
                phase,
                dir,
            } => match (phase, dir) {
                _ if rows == 0 => Err("bench memory: --rows must be >= 1".into()),
                (Some(phase), Some(dir)) => gaitlab::bench::measure_memory(&phase, &dir, rows),
                (None, None) => gaitlab::bench::bench_memory(rows, out.as_deref()),
                _ => Err("bench memory: --phase and --dir go together".into()),
            },
            BenchWhat::Scaling {
                file,
                algorithm,
                steps,
                out,
            } => gaitlab::bench::bench_scaling(&file, &algorithm, steps, out.as_deref()),
            BenchWhat::Env {
                envs,
                steps,
                repeats,
                pybullet,
            } => gaitlab::bench::bench_env(
                &gaitlab::env::EnvConfig::default(),
                envs,
                steps,
                repeats,
                pybullet.as_deref(),
            ),
            BenchWhat::Sim {
                steps,
                settings,
                repeats,
                pybullet,
            } => load_setup(settings.as_deref()).and_then(|setup| {
                gaitlab::bench::bench_sim(&setup, steps, repeats, pybullet.as_deref())
            }),
        },
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::FAILURE
        }
    }
}

fn cmd_experiment(
    file: &std::path::Path,
    list: bool,
    job: Option<&str>,
    options: gaitlab::experiment::runner::RunOptions,
    emit: Option<&str>,
) -> Result<(), String> {
    use gaitlab::experiment::{runner, ExperimentConfig};
    let cfg = ExperimentConfig::from_file(file)?;
    if list {
        for (i, j) in cfg.jobs().iter().enumerate() {
            println!("{i}\t{}", j.id());
        }
        return Ok(());
    }
    if let Some(kind) = emit {
        if kind != "slurm" {
            return Err(format!("--emit {kind}: only `slurm` is supported"));
        }
        // Slurm opens --output before the script runs: the directory first.
        let logs = cfg.experiment_dir().join("slurm");
        gaitlab::io::create_dir(&logs).map_err(|e| format!("{}: {e}", logs.display()))?;
        for (path, text) in [
            (
                cfg.experiment_dir().join(format!("{}.slurm", cfg.name)),
                runner::slurm_script(&cfg, file),
            ),
            (
                cfg.experiment_dir()
                    .join(format!("{}.tables.slurm", cfg.name)),
                runner::slurm_tables_script(&cfg),
            ),
        ] {
            gaitlab::io::write_atomic(&path, text.as_bytes()).map_err(|e| e.to_string())?;
            println!("wrote {}", path.display());
        }
        return Ok(());
    }
    let jobs = match job {
        Some(id) => vec![runner::find_job(&cfg, id)?],
        None => cfg.jobs(),
    };
    if options.threads == Some(0) {
        return Err("--threads must be >= 1".into());
    }
    runner::check_memory(&cfg, &jobs, &options)
        .map_err(|e| format!("experiment file {}: {e}", file.display()))?;
    gaitlab::experiment::stop::stop_on_signals()
        .map_err(|e| format!("cannot install the stop signals: {e}"))?;
    match runner::run_jobs(&cfg, &jobs, &options) {
        Err(gaitlab::experiment::ExperimentError::Stopped(why)) => {
            eprintln!("gaitlab: stopped on a signal at a checkpoint ({why}); rerun to resume");
            std::process::exit(gaitlab::experiment::error::STOPPED_EXIT_CODE.into());
        }
        other => other?,
    };
    if job.is_none() {
        let dir = cfg.experiment_dir();
        for f in gaitlab::results::tables::write_all(&dir)? {
            println!("wrote {}", f.display());
        }
        // Fig. 5: the first seed of each algorithm, walking.
        for alg in &cfg.algorithms {
            let job = gaitlab::experiment::Job {
                algorithm: *alg,
                seed: cfg.seeds[0],
            };
            let out = dir.join("figures").join(format!("fig5_{}", alg.name()));
            for f in gaitlab::results::render::render(&job.dir(&dir), Some(&out))? {
                println!("wrote {}", f.display());
            }
        }
    }
    Ok(())
}

/// `gaitlab ftg`: the ES alone, in the world and on the robot of
/// `settings`, the FTG's feet where the robot's spec and URDF put them.
fn ftg_es(
    settings: Option<&std::path::Path>,
    es: gaitlab::ftg::es::EsConfig,
    iterations: usize,
    seed: u64,
    out: &std::path::Path,
) -> Result<String, String> {
    let env = gaitlab::env::EnvConfig {
        sim: load_setup(settings)?,
        ..Default::default()
    };
    let robot = gaitlab::robot::Quadruped::load(&env.sim).map_err(|e| e.to_string())?;
    let ftg = gaitlab::ftg::FtgConfig {
        nominal_feet: robot.spec.nominal_feet,
        com_offset: robot.com_offset,
        ..Default::default()
    };
    gaitlab::ftg::run::run_ftg_es(&env, ftg, es, iterations, seed, out)
}

/// The second robot the cross-check runs.
const ALIENGO_SPEC: &str = "assets/aliengo/robot.yaml";

fn cmd_crosscheck(
    settings: Option<&std::path::Path>,
    out: &std::path::Path,
    seed: u64,
    python: String,
    metagym: bool,
) -> Result<(), String> {
    use gaitlab::crosscheck;
    let setup = load_setup(settings)?;
    let pybullet = crosscheck::Pybullet {
        python,
        ..Default::default()
    };
    let profile = |name: &str| SimSetup::profile(name).map_err(|e| e.to_string());
    let robot_name = |s: &SimSetup| -> Result<String, String> {
        Ok(gaitlab::robot::RobotSpec::from_file(&s.robot)
            .map_err(|e| e.to_string())?
            .name)
    };
    let mut comparisons =
        crosscheck::standard_comparisons(&setup, &pybullet.data_urdf(&robot_name(&setup)?)?, true);
    comparisons.push(crosscheck::default_profile_comparison(&profile(
        "pybullet",
    )?));
    let scenarios = crosscheck::scenarios(&setup, seed);
    let runs = out.join("runs");
    let mut results = crosscheck::run(&comparisons, &scenarios, &runs, &pybullet)?;
    // The second robot in the same world, on its own scenarios (its pose
    // and start height).
    let aliengo = setup
        .with_robot(std::path::Path::new(ALIENGO_SPEC))
        .map_err(|e| e.to_string())?;
    if aliengo.robot != setup.robot {
        let pairs = crosscheck::standard_comparisons(
            &aliengo,
            &pybullet.data_urdf(&robot_name(&aliengo)?)?,
            false,
        );
        let scenarios = crosscheck::scenarios(&aliengo, seed);
        results.extend(crosscheck::run(&pairs, &scenarios, &runs, &pybullet)?);
    }
    if metagym {
        let pairs = crosscheck::metagym_comparisons(&profile("metagym")?, &profile("etgrl_train")?);
        let scenarios = crosscheck::metagym_scenarios(&setup, seed);
        results.extend(crosscheck::run(&pairs, &scenarios, &runs, &pybullet)?);
    }
    let env_layer = if metagym {
        let worlds = [
            ("default", profile("metagym")?),
            ("etgrl_train", profile("etgrl_train")?),
        ];
        let scenarios = crosscheck::env_layer::env_scenarios(seed);
        crosscheck::env_layer::run(&worlds, &scenarios, &runs, &pybullet)?
    } else {
        Vec::new()
    };
    let command = std::env::args().collect::<Vec<_>>().join(" ");
    crosscheck::write_report(&results, &env_layer, out, &command)?;
    for r in &results {
        let worst = r
            .scenarios
            .iter()
            .map(|s| s.max_position_error)
            .fold(0.0, f64::max);
        println!("{:<70} max base position error {worst:.2e} m", r.label);
    }
    for e in &env_layer {
        println!(
            "env layer, {} / {}: {} of {} rows within {:.0e}; {}",
            e.world,
            e.scenario,
            e.rows_within_tolerance,
            e.rows,
            crosscheck::env_layer::TOLERANCE,
            e.cause
        );
    }
    println!("report: {}", out.join("crosscheck.md").display());
    Ok(())
}

struct SimArgs {
    scenario: Scenario,
    targets: Option<PathBuf>,
    settings: Option<PathBuf>,
    urdf: Option<PathBuf>,
    substeps: Option<u32>,
    dt: Option<f64>,
    steps: usize,
    seed: u64,
    out: PathBuf,
    write_targets: Option<PathBuf>,
}

fn load_setup(path: Option<&std::path::Path>) -> Result<SimSetup, String> {
    match path {
        Some(path) => SimSetup::from_yaml_file(path).map_err(|e| e.to_string()),
        None => Ok(SimSetup::default()),
    }
}

fn cmd_sim(args: SimArgs) -> Result<(), String> {
    let mut setup = load_setup(args.settings.as_deref())?;
    if let Some(urdf) = args.urdf {
        setup.urdf = urdf;
    }
    if let Some(n) = args.substeps {
        setup.substeps = n;
    }
    if let Some(dt) = args.dt {
        setup.engine.time_step = dt;
    }
    let control_dt = setup.control_dt();
    let pose = setup.initial_pose;
    let drive = match (&args.targets, args.scenario) {
        (Some(path), _) => {
            Drive::Targets(scenario::read_targets_csv(path).map_err(|e| e.to_string())?)
        }
        (None, Scenario::Stand) => Drive::Targets(scenario::stand(&pose, args.steps)),
        (None, Scenario::Trot) => {
            Drive::Targets(scenario::trot(&pose, args.steps, control_dt, 0.5))
        }
        (None, Scenario::Drop) => {
            setup.base_height = 0.4;
            Drive::Targets(scenario::stand(&pose, args.steps))
        }
        (None, Scenario::Collapse) => Drive::Limp(args.steps),
        (None, Scenario::Random) => Drive::Targets(scenario::smooth_random(
            &pose, args.steps, control_dt, args.seed,
        )),
    };
    if let (Some(path), Drive::Targets(rows)) = (&args.write_targets, &drive) {
        scenario::write_targets_csv(path, rows).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    let mut sim = QuadrupedSim::from_setup(&setup).map_err(|e| e.to_string())?;
    let states = run_drive(&mut sim, &drive).map_err(|e| e.to_string())?;
    write_trajectory_csv(&args.out, &states).map_err(|e| format!("{}: {e}", args.out.display()))?;
    let summary = summarize(&states, 0.0);
    println!(
        "{}",
        serde_json::to_string(&summary).map_err(|e| e.to_string())?
    );
    Ok(())
}
