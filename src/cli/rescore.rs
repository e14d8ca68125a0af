use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// An experiment's results directory (RUN_DIR, jobs RUN_DIR/ALG/seedK).
    run_dir: PathBuf,
}

impl Args {
    pub fn run(self) -> anyhow::Result<()> {
        let threads = gaitlab::experiment::runner::available_cores();
        gaitlab::results::rescore_run(&self.run_dir, threads, &mut |r| {
            let trot = r
                .trot_success_rate
                .map_or("no held-out starts".to_string(), |t| {
                    format!("trot success {t:.2} of {} held-out starts", r.episodes)
                });
            let what = if r.changed { "rescored" } else { "unchanged" };
            let sealed = if r.sealed {
                "; final_policy sealed"
            } else {
                ""
            };
            eprintln!("{what} {}: {trot}{sealed}", r.job.display());
        })?;
        Ok(())
    }
}
