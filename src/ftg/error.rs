//! What the trajectory generator and its ES report when they cannot go on.

use std::path::PathBuf;

use crate::check::ConfigError;
use crate::env::EnvError;
use crate::sim::SimError;

/// The error of a residual policy the ES runs with (a learner's network
/// that failed), kept with its own type behind the box.
pub type PolicyError = Box<dyn std::error::Error + Send + Sync>;

#[derive(Debug, thiserror::Error)]
pub enum FtgError {
    /// A generator or ES setting refused by its check.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The key-point fit cannot be made (what and why).
    #[error("{0}")]
    Fit(String),
    /// A generator file (ftg.yaml) that cannot be read or is refused.
    #[error("FTG file {}: {detail}", path.display())]
    File { path: PathBuf, detail: String },
    /// A file the ES run writes (its log, its plot).
    #[error("{}: {detail}", path.display())]
    Write { path: PathBuf, detail: String },
    /// The world the generator runs in.
    #[error(transparent)]
    Env(#[from] EnvError),
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error(transparent)]
    Plot(#[from] crate::plot::PlotError),
    /// The residual policy the ES runs with.
    #[error(transparent)]
    Policy(PolicyError),
    /// The ES asked for something it cannot do (no starts; an evaluation
    /// that did not run).
    #[error("{0}")]
    Es(String),
}
