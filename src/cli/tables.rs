use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    dir: PathBuf,
}

impl Args {
    pub fn run(self) -> anyhow::Result<()> {
        let files = gaitlab::results::tables::write_all(&self.dir)?;
        super::print_written(&files);
        Ok(())
    }
}
