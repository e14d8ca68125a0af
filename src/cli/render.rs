use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    checkpoint: PathBuf,
    #[arg(long)]
    out: Option<PathBuf>,
    /// Also the episode as walk.mp4, every control step a frame (needs
    /// ffmpeg).
    #[arg(long)]
    mp4: bool,
}

impl Args {
    pub fn run(self) -> anyhow::Result<()> {
        let files =
            gaitlab::results::render::render_with(&self.checkpoint, self.out.as_deref(), self.mp4)?;
        super::print_written(&files);
        Ok(())
    }
}
