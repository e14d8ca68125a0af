use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    /// A run directory (RUN_DIR) or a directory of them (docs/results).
    dir: PathBuf,
}

impl Args {
    /// Exits 1 when anything is inconsistent.
    pub fn run(self) -> anyhow::Result<ExitCode> {
        let report =
            gaitlab::results::verify::verify_tree(&self.dir).map_err(anyhow::Error::msg)?;
        print!("{}", report.text());
        Ok(if report.inconsistent() > 0 {
            ExitCode::FAILURE
        } else {
            ExitCode::SUCCESS
        })
    }
}
