//! Experiments: configuration, the job runner, evaluation, tables, figures
//! and renders.

pub mod archive;
pub mod checks;
pub mod config;
pub mod error;
pub mod evaluation;
pub mod guard;
pub mod render;
pub mod report;
pub mod runner;
pub mod scene;
pub mod sensitivity;
pub mod stats;
pub mod tables;
pub mod trainer;

pub use config::{Algorithm, ExperimentConfig, Job};
pub use error::ExperimentError;
