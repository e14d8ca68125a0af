//! Benchmarks printed by `gaitlab bench`: each prints its figures and the
//! ratio against a baseline measured in the same run. One file per
//! benchmark, beside the harness they share.

mod env;
mod harness;
mod learners;
mod memory;
mod scaling;
mod sim;
mod train;

pub use env::bench_env;
pub use learners::{bench_learners, measure_learners, LEARNER_MEASUREMENTS};
pub use memory::{bench_memory, measure_memory};
pub use scaling::bench_scaling;
pub use sim::{bench_engines, bench_sim, fast_setup};
pub use train::{bench_train, measure_train};
