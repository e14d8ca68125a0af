use std::path::PathBuf;

use clap::Subcommand;
use gaitlab::bench;
use gaitlab::robot::SimSetup;

#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    what: What,
}

#[derive(Subcommand)]
enum What {
    /// PPO update throughput and SAC updates/s, paper-sized networks, 1 and
    /// 2 threads (each in its own process, so that the thread count takes);
    /// with --torch, the same updates in torch in the same run, and the
    /// ratios.
    Learners {
        #[arg(long, default_value_t = 3, value_parser = super::at_least_one)]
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
              value_parser = clap::builder::PossibleValuesParser::new(bench::LEARNER_MEASUREMENTS))]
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
        #[arg(long, default_value_t = 8192, value_parser = clap::value_parser!(u64).range(1..))]
        ppo_steps: u64,
        /// SAC environment steps (the first 1000 random).
        #[arg(long, default_value_t = 3500, value_parser = clap::value_parser!(u64).range(2..))]
        sac_steps: u64,
        /// Internal: measure in this process only, JSON lines out.
        #[arg(long, hide = true)]
        this_process: bool,
    },
    /// Peak memory of a SAC learner with a full replay buffer while it
    /// checkpoints and resumes, against copying the buffer into a tensor.
    Memory {
        /// Replay buffer rows (the sweep's buffer_size).
        #[arg(long, default_value_t = 1_000_000, value_parser = super::at_least_one)]
        rows: usize,
        /// Also write the report here.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Internal: one phase in this process (save, resume, tensor).
        #[arg(long, hide = true, requires = "dir")]
        phase: Option<String>,
        /// Internal: the phase's checkpoint directory.
        #[arg(long, hide = true, requires = "phase")]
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
        #[arg(long, default_value_t = 8, value_parser = super::at_least_one)]
        envs: usize,
        #[arg(long, default_value_t = 300, value_parser = super::at_least_one)]
        steps: usize,
        #[arg(long, default_value_t = 3, value_parser = super::at_least_one)]
        repeats: usize,
        #[arg(long)]
        pybullet: Option<PathBuf>,
    },
    /// A1 under the PD at the paper's settings: sim and control steps/s on one core.
    Sim {
        #[arg(long, default_value_t = 2000, value_parser = super::at_least_one)]
        steps: usize,
        /// Settings (YAML, `SimSetup`); the paper's by default.
        #[arg(long)]
        settings: Option<PathBuf>,
        /// Runs per measurement; the best is reported.
        #[arg(long, default_value_t = 3, value_parser = super::at_least_one)]
        repeats: usize,
        /// Also run pybullet on the same scenario in the same run (this
        /// replay script) and print the ratios.
        #[arg(long)]
        pybullet: Option<PathBuf>,
        /// `mujoco`: the settings' world in Bullet and in MuJoCo
        /// (`experiments/sim/mujoco.yaml`'s engine settings), in the same
        /// run, with the ratio.
        #[arg(long, value_parser = ["mujoco"])]
        engine: Option<String>,
        /// With `--engine`, also write the figures (Markdown) here.
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

impl Args {
    pub fn run(self) -> anyhow::Result<()> {
        match self.what {
            What::Learners {
                repeats,
                torch,
                python,
                out,
                this_process,
                only,
            } => {
                if this_process {
                    bench::measure_learners(repeats, only.as_deref())
                } else {
                    bench::bench_learners(repeats, torch.as_deref(), &python, out.as_deref())
                }
            }
            What::Train {
                sb3,
                python,
                out,
                ppo_steps,
                sac_steps,
                this_process,
            } => {
                if this_process {
                    bench::measure_train(ppo_steps, sac_steps, 1000.min(sac_steps / 2))
                } else {
                    bench::bench_train(
                        sb3.as_deref(),
                        &python,
                        out.as_deref(),
                        ppo_steps,
                        sac_steps,
                    )
                }
            }
            What::Memory {
                rows,
                out,
                phase,
                dir,
            } => match (phase, dir) {
                (Some(phase), Some(dir)) => bench::measure_memory(&phase, &dir, rows),
                _ => bench::bench_memory(rows, out.as_deref()),
            },
            What::Scaling {
                file,
                algorithm,
                steps,
                out,
            } => bench::bench_scaling(&file, &algorithm, steps, out.as_deref()),
            What::Env {
                envs,
                steps,
                repeats,
                pybullet,
            } => bench::bench_env(
                &gaitlab::env::EnvConfig::default(),
                envs,
                steps,
                repeats,
                pybullet.as_deref(),
            ),
            What::Sim {
                steps,
                settings,
                repeats,
                pybullet,
                engine,
                out,
            } => {
                let setup = super::load_setup(settings.as_deref())?;
                match engine {
                    None => bench::bench_sim(&setup, steps, repeats, pybullet.as_deref()),
                    Some(_) => engines(setup, steps, repeats, out.as_deref()),
                }
            }
        }
    }
}

/// `bench sim --engine mujoco`: the setup's world in Bullet and in MuJoCo.
fn engines(
    setup: SimSetup,
    steps: usize,
    repeats: usize,
    out: Option<&std::path::Path>,
) -> anyhow::Result<()> {
    let bullet = SimSetup {
        mujoco: None,
        ..setup.clone()
    };
    let mujoco = SimSetup {
        mujoco: SimSetup::profile("mujoco")
            .map_err(anyhow::Error::msg)?
            .mujoco,
        ..setup
    };
    bench::bench_engines(&bullet, &mujoco, steps, repeats, out)
}
