use std::path::PathBuf;

use clap::ValueEnum;
use gaitlab::robot::run::{run_drive, summarize, write_trajectory_csv};
use gaitlab::robot::scenario::{self, Drive};
use gaitlab::robot::QuadrupedSim;
use gaitlab::sim::World;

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

#[derive(clap::Args)]
pub struct Args {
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
    /// In the MuJoCo world, also write the MJCF it compiled (the robot as
    /// MuJoCo sees it, at the start pose).
    #[arg(long)]
    write_mjcf: Option<PathBuf>,
}

impl Args {
    pub fn run(self) -> anyhow::Result<()> {
        let mut setup = super::load_setup(self.settings.as_deref())?;
        if let Some(urdf) = self.urdf {
            setup.urdf = urdf;
        }
        if let Some(n) = self.substeps {
            setup.substeps = n;
        }
        if let Some(dt) = self.dt {
            setup.engine.time_step = dt;
        }
        let control_dt = setup.control_dt();
        let pose = setup.initial_pose;
        let drive = match (&self.targets, self.scenario) {
            (Some(path), _) => {
                Drive::Targets(scenario::read_targets_csv(path).map_err(anyhow::Error::msg)?)
            }
            (None, Scenario::Stand) => Drive::Targets(scenario::stand(&pose, self.steps)),
            (None, Scenario::Trot) => {
                Drive::Targets(scenario::trot(&pose, self.steps, control_dt, 0.5))
            }
            (None, Scenario::Drop) => {
                setup.base_height = 0.4;
                Drive::Targets(scenario::stand(&pose, self.steps))
            }
            (None, Scenario::Collapse) => Drive::Limp(self.steps),
            (None, Scenario::Random) => Drive::Targets(scenario::smooth_random(
                &pose, self.steps, control_dt, self.seed,
            )),
        };
        if let (Some(path), Drive::Targets(rows)) = (&self.write_targets, &drive) {
            scenario::write_targets_csv(path, rows)
                .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        }
        let mut sim = QuadrupedSim::from_setup(&setup).map_err(anyhow::Error::msg)?;
        if let Some(path) = &self.write_mjcf {
            let World::Mujoco(world) = sim.world() else {
                anyhow::bail!("--write-mjcf: the settings name the Bullet world, not MuJoCo's");
            };
            gaitlab::io::write_user_path(path, world.mjcf().as_bytes())
                .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        }
        let states = run_drive(&mut sim, &drive).map_err(anyhow::Error::msg)?;
        write_trajectory_csv(&self.out, &states)
            .map_err(|e| anyhow::anyhow!("{}: {e}", self.out.display()))?;
        let summary = summarize(&states, 0.0);
        println!(
            "{}",
            serde_json::to_string(&summary).map_err(anyhow::Error::msg)?
        );
        Ok(())
    }
}
