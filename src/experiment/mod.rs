//! Experiments: configuration, the job runner, the trainer, evaluation,
//! the job directory's guard and archive. What reads finished jobs (tables,
//! figures, report, renders, sensitivity, statistics) is `crate::results`.

pub mod archive;
pub mod checks;
pub mod config;
pub mod error;
pub mod evaluation;
pub mod events;
pub mod guard;
pub mod job_dir;
pub mod runner;
pub mod trainer;

pub use config::{Algorithm, ExperimentConfig, Job};
pub use error::ExperimentError;
