//! Benchmarks printed by `gaitlab bench`.

use std::time::Instant;

use crate::robot::scenario;
use crate::robot::{A1Setup, A1Sim, DEFAULT_POSE};
use crate::sim::SimError;

/// Control steps/s and simulation steps/s of the A1 under the PD, standing
/// and trotting, at the paper's settings, on the calling thread.
pub fn bench_sim(setup: &A1Setup, control_steps: usize) -> Result<(), SimError> {
    println!(
        "A1 under the PD: dt {} s, {} solver iterations, {} substeps a control step, one core",
        setup.engine.time_step, setup.engine.solver_iterations, setup.substeps
    );
    let trot = scenario::trot(control_steps, setup.control_dt(), 0.5);
    let stand = vec![DEFAULT_POSE; control_steps];
    for (name, rows) in [("stand", &stand), ("trot", &trot)] {
        let mut sim = A1Sim::from_setup(setup)?;
        let start = Instant::now();
        for row in rows.iter() {
            sim.control_step(row)?;
            std::hint::black_box(sim.state()?);
        }
        let secs = start.elapsed().as_secs_f64();
        let control = rows.len() as f64 / secs;
        println!(
            "{name:>6}: {control:9.0} control steps/s  {:10.0} sim steps/s  ({} control steps in {secs:.2} s)",
            control * setup.substeps as f64,
            rows.len()
        );
    }
    Ok(())
}
