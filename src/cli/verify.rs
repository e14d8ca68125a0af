use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    /// A run directory (RUN_DIR) or a directory of them (docs/results).
    dir: PathBuf,
}

impl Args {
    /// Exits 1 when anything is inconsistent.
    pub fn run(self) -> Result<ExitCode, String> {
        let report = gaitlab::results::verify::verify_tree(&self.dir).map_err(|e| e.to_string())?;
        print!("{}", report.text());
        Ok(if report.inconsistent() > 0 {
            ExitCode::FAILURE
        } else {
            ExitCode::SUCCESS
        })
    }
}
