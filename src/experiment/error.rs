//! What the experiment layer reports when it cannot go on. Each variant
//! names what failed: a path, a setting, a learner, or the layers below.

use std::path::{Path, PathBuf};

use crate::rl::RlError;

/// The exit code of a run stopped on a signal at its checkpoints (BSD's
/// EX_TEMPFAIL: try again), which the Slurm script requeues on.
pub const STOPPED_EXIT_CODE: u8 = 75;

#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    /// A file or directory that could not be read, written, listed or
    /// parsed, with why.
    #[error("{}: {detail}", path.display())]
    Path { path: PathBuf, detail: String },
    /// A file of a kind (experiment file, sensitivity file, checkpoint)
    /// that is refused: malformed, or a setting in it out of range (the
    /// detail names the key).
    #[error("{what} {}: {detail}", path.display())]
    File {
        what: &'static str,
        path: PathBuf,
        detail: String,
    },
    /// A setting or a request refused; the message names the key or the
    /// job and what is accepted.
    #[error("{0}")]
    Invalid(String),
    /// A setting refused by its check, naming its key.
    #[error(transparent)]
    Config(#[from] crate::check::ConfigError),
    /// The generator or its ES.
    #[error(transparent)]
    Ftg(#[from] crate::ftg::FtgError),
    /// The environment.
    #[error(transparent)]
    Env(#[from] crate::env::EnvError),
    /// The simulation and the robot.
    #[error(transparent)]
    Sim(#[from] crate::sim::SimError),
    /// A figure.
    #[error(transparent)]
    Plot(#[from] crate::plot::PlotError),
    /// A YAML file refused before parsing (too large, too deep).
    #[error(transparent)]
    Yaml(#[from] crate::io::YamlFileError),
    /// The run was asked to stop (SIGUSR1 or SIGTERM: a cluster's
    /// pre-timeout or preemption signal) and each job stopped at its next
    /// checkpoint; rerunning resumes them, with the numbers of a run never
    /// stopped. The process exits with [`STOPPED_EXIT_CODE`].
    #[error("stopped on a signal at a checkpoint ({0}); rerun to resume")]
    Stopped(String),
    /// A job directory whose lock another process holds.
    #[error("{}: the job is being run by another process ({holder}); wait for it or stop it", dir.display())]
    Held { dir: PathBuf, holder: String },
    /// A learner that cannot go on (diverged, a checkpoint it cannot read).
    #[error(transparent)]
    Learner(#[from] RlError),
    /// Jobs of an experiment that failed, each as `ALG/seedK: why` (the
    /// others ran to the end).
    #[error("{}", .0.join("; "))]
    Jobs(Vec<String>),
    /// A value of gaitlab's own that could not be written out (a bug).
    #[error("internal error: {0}")]
    Internal(String),
}

impl ExperimentError {
    /// An error at `path`: `detail` says what went wrong there.
    pub fn at(path: &Path, detail: impl std::fmt::Display) -> Self {
        ExperimentError::Path {
            path: path.to_path_buf(),
            detail: detail.to_string(),
        }
    }

    /// `path`, a `what` (experiment file, checkpoint), refused for `detail`.
    pub fn file(what: &'static str, path: &Path, detail: impl std::fmt::Display) -> Self {
        ExperimentError::File {
            what,
            path: path.to_path_buf(),
            detail: detail.to_string(),
        }
    }

    /// A serialisation of gaitlab's own values that failed.
    pub fn internal(e: impl std::fmt::Display) -> Self {
        ExperimentError::Internal(e.to_string())
    }
}

pub type Result<T, E = ExperimentError> = std::result::Result<T, E>;
