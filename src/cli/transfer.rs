use std::path::PathBuf;

use gaitlab::results::transfer::{run, Options};

#[derive(clap::Args)]
pub struct Args {
    /// An experiment's results directory (RUN_DIR, jobs RUN_DIR/ALG/seedK).
    run_dir: PathBuf,
    /// Output directory [default: RUN_DIR/metagym].
    #[arg(long)]
    out: Option<PathBuf>,
    /// MetaGym's dynamics: default (A1GymEnv's, the paper's world) or
    /// etgrl_train (ETG-RL train.py's dynamic_param).
    #[arg(long, default_value_t = Options::default().world)]
    world: String,
    /// The Python with metagym (`bash .ci/setup` installs it).
    #[arg(long, default_value_t = Options::default().python)]
    python: String,
    /// Threads for gaitlab's side [default: the cores].
    #[arg(long, value_parser = super::at_least_one)]
    threads: Option<usize>,
    /// Only the first N held-out starts [default: all of them].
    #[arg(long, value_parser = super::at_least_one)]
    starts: Option<usize>,
}

impl Args {
    pub fn run(self) -> anyhow::Result<()> {
        let options = Options {
            python: self.python,
            world: self.world,
            threads: self
                .threads
                .unwrap_or_else(gaitlab::experiment::runner::available_cores),
            starts: self.starts,
            ..Default::default()
        };
        let out = self.out.unwrap_or_else(|| self.run_dir.join("metagym"));
        let files = run(&self.run_dir, &out, &options)?;
        super::print_written(&files);
        Ok(())
    }
}
