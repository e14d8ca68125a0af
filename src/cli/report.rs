use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    dir: PathBuf,
    /// Default: DIR/index.html.
    #[arg(long)]
    out: Option<PathBuf>,
}

impl Args {
    pub fn run(self) -> anyhow::Result<()> {
        let file = gaitlab::results::report::write(&self.dir, self.out.as_deref())?;
        super::print_written(&[file]);
        Ok(())
    }
}
