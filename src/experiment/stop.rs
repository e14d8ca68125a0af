//! A run's stop request: SIGUSR1 or SIGTERM (a cluster's pre-timeout
//! signal) set a flag that each job reads at its checkpoints.

static STOP: std::sync::OnceLock<std::sync::Arc<std::sync::atomic::AtomicBool>> =
    std::sync::OnceLock::new();

/// Makes SIGUSR1 and SIGTERM ask the run to stop: each job then runs on to
/// its next scheduled checkpoint, writes it and stops (the Slurm script's
/// `--signal` comes that long before the time limit).
pub fn stop_on_signals() -> std::io::Result<()> {
    let flag = STOP.get_or_init(Default::default);
    for signal in [signal_hook::consts::SIGUSR1, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(signal, flag.clone())?;
    }
    Ok(())
}

/// Whether a signal asked the run to stop.
pub fn stop_requested() -> bool {
    STOP.get()
        .is_some_and(|f| f.load(std::sync::atomic::Ordering::SeqCst))
}
