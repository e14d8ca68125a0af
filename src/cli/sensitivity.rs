use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    run_dir: PathBuf,
    #[arg(long, default_value = gaitlab::results::sensitivity::DEFAULT_FILE)]
    file: PathBuf,
    /// Default: RUN_DIR/sensitivity.
    #[arg(long)]
    out: Option<PathBuf>,
}

impl Args {
    pub fn run(self) -> anyhow::Result<()> {
        let out = self
            .out
            .unwrap_or_else(|| self.run_dir.join(gaitlab::results::tables::SENSITIVITY));
        let files = gaitlab::results::sensitivity::run(&self.run_dir, &self.file, &out)?;
        super::print_written(&files);
        Ok(())
    }
}
