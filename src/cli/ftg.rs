use std::path::PathBuf;

use gaitlab::ftg::es::EsConfig;

#[derive(clap::Args)]
pub struct Args {
    #[arg(long, default_value_t = 10, value_parser = super::at_least_one)]
    iterations: usize,
    /// Samples per iteration (the paper's, `EsConfig`'s default).
    #[arg(long, default_value_t = EsConfig::default().population, value_parser = super::at_least_one)]
    population: usize,
    /// Control steps per evaluation episode (the paper's, `EsConfig`'s
    /// default).
    #[arg(long, default_value_t = EsConfig::default().episode_steps, value_parser = super::at_least_one)]
    episode_steps: usize,
    #[arg(long, default_value_t = EsConfig::default().threads, value_parser = super::at_least_one)]
    threads: usize,
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// The world and robot (YAML, `SimSetup`, e.g. `profile: metagym`
    /// and `robot: assets/aliengo/robot.yaml`); the paper's by default.
    #[arg(long)]
    settings: Option<PathBuf>,
    #[arg(long, default_value = "results/ftg")]
    out: PathBuf,
}

impl Args {
    /// The ES alone, in the world and on the robot of `settings`, the
    /// FTG's feet where the robot's spec and URDF put them.
    pub fn run(self) -> anyhow::Result<()> {
        let es = EsConfig {
            population: self.population,
            episode_steps: self.episode_steps,
            threads: self.threads,
            ..Default::default()
        };
        let env = gaitlab::env::EnvConfig {
            sim: super::load_setup(self.settings.as_deref())?,
            ..Default::default()
        };
        let robot = gaitlab::robot::Quadruped::load(&env.sim).map_err(anyhow::Error::msg)?;
        let ftg = gaitlab::ftg::FtgConfig {
            nominal_feet: robot.spec.nominal_feet,
            com_offset: robot.com_offset,
            ..Default::default()
        };
        let summary =
            gaitlab::ftg::run::run_ftg_es(&env, ftg, es, self.iterations, self.seed, &self.out)
                .map_err(anyhow::Error::msg)?;
        println!("{summary}");
        println!(
            "wrote {}/ftg.yaml, es.csv, foot_trajectories.svg/png",
            self.out.display()
        );
        Ok(())
    }
}
