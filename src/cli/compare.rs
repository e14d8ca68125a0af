use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// A comparisons file (e.g. experiments/claims/verdicts.yaml).
    file: PathBuf,
}

impl Args {
    pub fn run(self) -> anyhow::Result<()> {
        let file = gaitlab::results::verdicts::read(&self.file)?;
        let files = gaitlab::results::verdicts::write(&file)?;
        super::print_written(&files);
        Ok(())
    }
}
