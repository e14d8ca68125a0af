use std::path::PathBuf;

use clap::ValueEnum;
use gaitlab::results::export::{export_job, Format};

/// `gaitlab export --format`.
#[derive(Clone, Copy, Debug, ValueEnum)]
enum ExportFormat {
    Npz,
    Onnx,
}

#[derive(clap::Args)]
pub struct Args {
    /// A job directory: RUN_DIR/ALG/seedK.
    job: PathBuf,
    /// npz: everything, generator included; onnx: the network alone,
    /// raw observation to action.
    #[arg(long, value_enum, default_value_t = ExportFormat::Npz)]
    format: ExportFormat,
    /// Output file [default: JOB/policy.npz or JOB/policy.onnx].
    #[arg(long)]
    out: Option<PathBuf>,
}

impl Args {
    pub fn run(self) -> anyhow::Result<()> {
        let format = match self.format {
            ExportFormat::Npz => Format::Npz,
            ExportFormat::Onnx => Format::Onnx,
        };
        let file = export_job(&self.job, self.out.as_deref(), format)?;
        super::print_written(&[file]);
        Ok(())
    }
}
