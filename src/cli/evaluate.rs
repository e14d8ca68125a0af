use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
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
}

/// `--starts`: 1 to 1000.
fn evaluation_starts(text: &str) -> Result<usize, String> {
    match text.parse::<usize>() {
        Ok(n) if (1..=1000).contains(&n) => Ok(n),
        Ok(n) => Err(format!(
            "{n} is not in 1..=1000 (1000 starts take about an hour on 2 cores)"
        )),
        Err(e) => Err(e.to_string()),
    }
}

impl Args {
    pub fn run(self) -> anyhow::Result<()> {
        let line = gaitlab::results::render::evaluate_job(
            &self.job,
            self.starts,
            self.seed,
            self.out.as_deref(),
        )?;
        println!("{line}");
        Ok(())
    }
}
