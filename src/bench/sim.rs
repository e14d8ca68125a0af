//! `gaitlab bench sim`: the A1 under the PD, control and simulation steps/s
//! on one core, against pybullet in the same run.

use std::path::Path;
use std::time::Instant;

use crate::robot::scenario;
use crate::robot::MOTORS;
use crate::robot::{QuadrupedSim, SimSetup};
use crate::sim::SimError;

use super::harness::{json_f64, python_bench};

/// Control steps/s of `rows` on a fresh world, best of `repeats` runs (the
/// best run is the one least disturbed by the rest of the machine).
fn control_steps_per_s(
    setup: &SimSetup,
    rows: &[[f64; MOTORS]],
    repeats: usize,
) -> Result<f64, SimError> {
    let mut best: f64 = 0.0;
    for _ in 0..repeats.max(1) {
        let mut sim = QuadrupedSim::from_setup(setup)?;
        let start = Instant::now();
        for row in rows {
            sim.control_step(row)?;
            std::hint::black_box(sim.state()?);
        }
        best = best.max(rows.len() as f64 / start.elapsed().as_secs_f64());
    }
    Ok(best)
}

/// The fast build: no broadphase pairs between a body's own links and no
/// disabled-motor rows (differs from pybullet by round-off; see the
/// cross-check report).
pub fn fast_setup(setup: &SimSetup) -> SimSetup {
    let mut fast = setup.clone();
    fast.import.broadphase_self_pairs = false;
    fast.import.disabled_motor_rows = false;
    fast
}

/// Control steps/s and simulation steps/s of the A1 under the PD, standing
/// and trotting, at the given settings, on the calling thread. With
/// `pybullet`, also runs the same standing scenario in pybullet in the same
/// run and prints the ratios.
pub fn bench_sim(
    setup: &SimSetup,
    control_steps: usize,
    repeats: usize,
    pybullet: Option<&Path>,
) -> anyhow::Result<()> {
    println!(
        "A1 under the PD: dt {} s, {} solver iterations, {} substeps a control step, one thread, best of {repeats}",
        setup.engine.time_step, setup.engine.solver_iterations, setup.substeps
    );
    let trot = scenario::trot(&setup.initial_pose, control_steps, setup.control_dt(), 0.5);
    let stand = scenario::stand(&setup.initial_pose, control_steps);
    let fast = fast_setup(setup);
    let mut standing = [0.0; 2];
    for (b, (build, s)) in [("pybullet-identical", setup), ("fast", &fast)]
        .into_iter()
        .enumerate()
    {
        for (name, rows) in [("stand", &stand), ("trot", &trot)] {
            let rate = control_steps_per_s(s, rows, repeats).map_err(anyhow::Error::msg)?;
            if name == "stand" {
                standing[b] = rate;
            }
            println!(
                "gaitlab {build:<19} {name:>5}: {rate:8.0} control steps/s {:9.0} sim steps/s",
                rate * setup.substeps as f64
            );
        }
    }
    let Some(script) = pybullet else {
        return Ok(());
    };
    let json = python_bench(
        script,
        setup,
        &[
            "--bench",
            &control_steps.to_string(),
            "--repeats",
            &repeats.to_string(),
        ],
    )?;
    let (pb_loop, pb_engine) = (
        json_f64(&json, "loop_control_steps_per_s")?,
        json_f64(&json, "engine_control_steps_per_s")?,
    );
    println!("pybullet, Python PD loop + RL state reads  stand: {pb_loop:8.0} control steps/s");
    println!(
        "pybullet engine alone (inside stepSimulation) stand: {pb_engine:8.0} control steps/s"
    );
    for (b, build) in ["pybullet-identical", "fast"].iter().enumerate() {
        println!(
            "ratio gaitlab {build:<19} / pybullet loop {:5.2}x   / pybullet engine {:5.2}x",
            standing[b] / pb_loop,
            standing[b] / pb_engine
        );
    }
    Ok(())
}

/// Bullet's world against MuJoCo's (`mujoco`: the setup's world with
/// MuJoCo's engine, `experiments/sim/mujoco.yaml`), standing and trotting,
/// control steps/s on the calling thread (one core: neither engine starts
/// threads), alternating the two engines in each round so that both see the
/// same machine; prints, and with `out` writes, the rates and the ratio.
pub fn bench_engines(
    bullet: &SimSetup,
    mujoco: &SimSetup,
    control_steps: usize,
    repeats: usize,
    out: Option<&Path>,
) -> anyhow::Result<()> {
    let trot = scenario::trot(
        &bullet.initial_pose,
        control_steps,
        bullet.control_dt(),
        0.5,
    );
    let stand = scenario::stand(&bullet.initial_pose, control_steps);
    let mut report = format!(
        "# Bullet and MuJoCo: control steps per second\n\n\
         `gaitlab bench sim --engine mujoco --steps {control_steps} --repeats {repeats}`: the A1 under \
         gaitlab's PD ({} substeps of {} s a control step, the state read every control step) in \
         Bullet's world (`experiments/sim/metagym.yaml`) and in MuJoCo's \
         (`experiments/sim/mujoco.yaml`, Debian's libmujoco {}), {control_steps} control steps from \
         the start, one thread, best of {repeats} runs, the engines alternating run by run. \
         Ratio: MuJoCo's rate over Bullet's.\n\n\
         | scenario | Bullet (control steps/s) | MuJoCo (control steps/s) | MuJoCo / Bullet |\n\
         |---|---:|---:|---:|\n",
        bullet.substeps,
        bullet.engine.time_step,
        crate::sim::mujoco::version(),
    );
    for (name, rows) in [("stand", &stand), ("trot", &trot)] {
        let (mut b, mut m) = (0.0f64, 0.0f64);
        for _ in 0..repeats.max(1) {
            b = b.max(control_steps_per_s(bullet, rows, 1).map_err(anyhow::Error::msg)?);
            m = m.max(control_steps_per_s(mujoco, rows, 1).map_err(anyhow::Error::msg)?);
        }
        println!(
            "{name:>5}: Bullet {b:8.0} control steps/s, MuJoCo {m:8.0} control steps/s, MuJoCo / Bullet {:5.2}x",
            m / b
        );
        report.push_str(&format!("| {name} | {b:.0} | {m:.0} | {:.2}x |\n", m / b));
    }
    super::harness::write_report(&report, out)?;
    if let Some(path) = out {
        println!("wrote {}", path.display());
    }
    Ok(())
}
