//! Experiments: configuration, the job runner, the trainer, evaluation,
//! the job directory's guard and archive. What reads finished jobs (tables,
//! figures, report, renders, sensitivity, statistics) is `crate::results`.

pub mod algorithm;
pub mod archive;
pub mod checks;
pub mod config;
pub mod error;
pub mod evaluation;
pub mod events;
pub mod guard;
pub mod job_dir;
mod logs;
pub mod records;
pub mod runner;
pub mod stop;
pub mod trainer;

pub use algorithm::Algorithm;
pub use config::ExperimentConfig;
pub use error::ExperimentError;
pub use job_dir::Job;
