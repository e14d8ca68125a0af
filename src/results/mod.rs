//! Readers of finished jobs, apart from the runner that makes them
//! (issue 30's results wing; its first part).
//!
//! - `es_phases`: each ES phase against the same seed without ES (the
//!   suspected mechanism, on the logs);
//! - `footfalls`: a job's footfall diagram (stance bars of the four feet);
//! - `refits`: the critic refits after ES phases, split by whether the
//!   phase moved the generator;
//! - `rescore`: a finished job's final policy evaluated again under its own
//!   protocol, its records completed with what later versions measure (the
//!   gait of every held-out episode), after checking that the evaluation
//!   reproduces every number already recorded;
//! - `verdicts`: arms of different experiments tested against each other,
//!   each pair on one held-out protocol (`gaitlab compare`);
//! - `verify`: a results tree's integrity (manifests, settings and robot
//!   files against each job's `job_config.json`).

pub mod arms;
pub mod cells;
pub mod comparison;
pub mod compute;
pub mod es_phases;
pub mod export;
pub mod figures;
pub mod footfalls;
pub mod heldout;
pub mod job_results;
pub mod npz;
pub mod onnx;
pub mod rates;
pub mod refits;
pub mod render;
pub mod report;
pub mod rescore;
pub mod run_log;
pub mod scene;
pub mod sensitivity;
pub mod stats;
pub mod steadiness;
pub mod table;
pub mod table1;
pub mod tables;
pub mod transfer;
pub mod verdicts;
pub mod verify;
pub mod video;

pub use rescore::{rescore_run, Rescored};
