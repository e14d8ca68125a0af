//! Errors of the simulation layer. Each names the file, element or value.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error("URDF file {path}: cannot read it: {source}")]
    UrdfRead {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("URDF file {path}: malformed: {message}")]
    UrdfMalformed { path: PathBuf, message: String },
    #[error("URDF file {path}: {element}: {message}")]
    UrdfElement {
        path: PathBuf,
        element: String,
        message: String,
    },
    #[error("URDF file {path}: motor joint '{joint}' is not there (revolute joints: {available})")]
    MissingJoint {
        path: PathBuf,
        joint: String,
        available: String,
    },
    #[error("URDF file {path}: link '{link}' is not there")]
    MissingLink { path: PathBuf, link: String },
    #[error("invalid {what}: {message}")]
    Invalid { what: String, message: String },
    /// A setting refused by its check (the error names the key).
    #[error("invalid {what}: {source}")]
    Setting {
        what: String,
        source: crate::check::ConfigError,
    },
    #[error("non-finite {what} at t = {time:.4} s: {values:?}")]
    NonFinite {
        what: String,
        time: f64,
        values: Vec<f64>,
    },
    #[error("simulation blew up at t = {time:.4} s: {message}")]
    BlownUp { time: f64, message: String },
    #[error("Bullet shim: {0}")]
    Shim(String),
    /// The MuJoCo shim, or MuJoCo's compiler on the generated MJCF.
    #[error("MuJoCo world: {0}")]
    Mujoco(String),
}

impl From<cxx::Exception> for SimError {
    fn from(e: cxx::Exception) -> Self {
        SimError::Shim(e.what().to_string())
    }
}
