use std::path::{Path, PathBuf};

use gaitlab::crosscheck::{self, engines, env_layer, ComparisonResult, Pybullet, Trajectory};
use gaitlab::robot::SimSetup;

/// The second robot the cross-check runs.
const ALIENGO_SPEC: &str = "assets/aliengo/robot.yaml";

#[derive(clap::Args)]
pub struct Args {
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
    /// Also run gaitlab's MuJoCo world (`experiments/sim/mujoco.yaml`)
    /// against MuJoCo's own Python bindings on the model it compiles, for
    /// the A1 and the Aliengo, and the two engines side by side.
    #[arg(long)]
    mujoco: bool,
}

fn profile(name: &str) -> anyhow::Result<SimSetup> {
    SimSetup::profile(name).map_err(anyhow::Error::msg)
}

fn robot_name(s: &SimSetup) -> anyhow::Result<String> {
    Ok(gaitlab::robot::RobotSpec::from_file(&s.robot)
        .map_err(anyhow::Error::msg)?
        .name)
}

impl Args {
    pub fn run(self) -> anyhow::Result<()> {
        let setup = super::load_setup(self.settings.as_deref())?;
        let pybullet = Pybullet {
            python: self.python.clone(),
            ..Default::default()
        };
        let runs = self.out.join("runs");
        let mut results = self.sim_layer(&setup, &pybullet, &runs)?;
        if self.metagym {
            let pairs =
                crosscheck::metagym_comparisons(&profile("metagym")?, &profile("etgrl_train")?);
            let scenarios = crosscheck::metagym_scenarios(&setup, self.seed);
            results.extend(crosscheck::run(&pairs, &scenarios, &runs, &pybullet)?);
        }
        let env_layer = if self.metagym {
            let worlds = [
                ("default", profile("metagym")?),
                ("etgrl_train", profile("etgrl_train")?),
            ];
            let scenarios = env_layer::env_scenarios(self.seed);
            env_layer::run(&worlds, &scenarios, &runs, &pybullet)?
        } else {
            Vec::new()
        };
        let (engine_rows, versions) = if self.mujoco {
            let versions = pybullet.mujoco_versions()?;
            let (mujoco, rows) = self.mujoco_layer(&pybullet, &runs)?;
            results.extend(mujoco);
            (rows, Some(versions))
        } else {
            (Vec::new(), None)
        };
        let command = std::env::args().collect::<Vec<_>>().join(" ");
        crosscheck::write_report(
            &results,
            &env_layer,
            &engine_rows,
            versions.as_deref(),
            &self.out,
            &command,
        )?;
        print_summary(&results, &env_layer, &self.out);
        Ok(())
    }

    /// gaitlab against pybullet: the A1 in the settings' world and the
    /// reference profile, then the second robot in the same world on its
    /// own scenarios (its pose and start height).
    fn sim_layer(
        &self,
        setup: &SimSetup,
        pybullet: &Pybullet,
        runs: &Path,
    ) -> anyhow::Result<Vec<ComparisonResult>> {
        let urdf = pybullet.data_urdf(&robot_name(setup)?)?;
        let mut comparisons = crosscheck::standard_comparisons(setup, &urdf, true);
        comparisons.push(crosscheck::default_profile_comparison(&profile(
            "pybullet",
        )?));
        let scenarios = crosscheck::scenarios(setup, self.seed);
        let mut results = crosscheck::run(&comparisons, &scenarios, runs, pybullet)?;
        let aliengo = setup
            .with_robot(Path::new(ALIENGO_SPEC))
            .map_err(anyhow::Error::msg)?;
        if aliengo.robot != setup.robot {
            let urdf = pybullet.data_urdf(&robot_name(&aliengo)?)?;
            let pairs = crosscheck::standard_comparisons(&aliengo, &urdf, false);
            let scenarios = crosscheck::scenarios(&aliengo, self.seed);
            results.extend(crosscheck::run(&pairs, &scenarios, runs, pybullet)?);
        }
        Ok(results)
    }
}

impl Args {
    /// The MuJoCo world against MuJoCo's bindings, then Bullet's world
    /// (`metagym`) beside MuJoCo's, for the A1 and the Aliengo.
    fn mujoco_layer(
        &self,
        pybullet: &Pybullet,
        runs: &Path,
    ) -> anyhow::Result<(Vec<ComparisonResult>, Vec<engines::EngineRow>)> {
        let robots = [
            ("a1", profile("metagym")?),
            (
                "aliengo",
                profile("metagym")?
                    .with_robot(Path::new(ALIENGO_SPEC))
                    .map_err(anyhow::Error::msg)?,
            ),
        ];
        let mut results = Vec::new();
        let mut rows = Vec::new();
        for (robot, bullet) in &robots {
            let mujoco = SimSetup {
                mujoco: profile("mujoco")?.mujoco,
                ..bullet.clone()
            };
            let scenarios = crosscheck::scenarios(&mujoco, self.seed);
            let pairs = [
                crosscheck::mujoco_comparisons(&[(robot, &mujoco)]).remove(0),
                engines::comparison(robot, bullet, &mujoco),
            ];
            results.extend(crosscheck::run(&pairs, &scenarios, runs, pybullet)?);
            let side = |label: &str| -> anyhow::Result<engines::EngineFigures> {
                let read = |s: &str| Trajectory::read(&runs.join(format!("{label}_{s}.csv")));
                let engine = if label.contains("mujoco") {
                    "mujoco"
                } else {
                    "bullet"
                };
                engines::figures(
                    engine,
                    &read("stand")?,
                    &read("drop")?,
                    &read("trot")?,
                    bullet.control_dt(),
                )
            };
            rows.push(engines::EngineRow {
                robot: robot.to_string(),
                bullet: side(&pairs[1].a.label)?,
                mujoco: side(&pairs[1].b.label)?,
                stand_variants: engines::stand_variants(bullet, &mujoco)?,
            });
        }
        Ok((results, rows))
    }
}

fn print_summary(results: &[ComparisonResult], env: &[env_layer::EnvLayerSummary], out: &Path) {
    for r in results {
        let worst = r
            .scenarios
            .iter()
            .map(|s| s.max_position_error)
            .fold(0.0, f64::max);
        println!("{:<70} max base position error {worst:.2e} m", r.label);
    }
    for e in env {
        println!(
            "env layer, {} / {}: {} of {} rows within {:.0e}; {}",
            e.world,
            e.scenario,
            e.rows_within_tolerance,
            e.rows,
            env_layer::TOLERANCE,
            e.cause
        );
    }
    println!("report: {}", out.join("crosscheck.md").display());
}
