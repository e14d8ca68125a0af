//! Benchmarks printed by `gaitlab bench`: each prints its figures and the
//! ratio against a baseline measured in the same run.

use std::path::Path;
use std::process::Command;
use std::time::Instant;

use crate::robot::scenario;
use crate::robot::{A1Setup, A1Sim, DEFAULT_POSE};
use crate::sim::SimError;

/// Control steps/s of `rows` on a fresh world, best of `repeats` runs (the
/// best run is the one least disturbed by the rest of the machine).
fn control_steps_per_s(
    setup: &A1Setup,
    rows: &[[f64; 12]],
    repeats: usize,
) -> Result<f64, SimError> {
    let mut best: f64 = 0.0;
    for _ in 0..repeats.max(1) {
        let mut sim = A1Sim::from_setup(setup)?;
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
pub fn fast_setup(setup: &A1Setup) -> A1Setup {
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
    setup: &A1Setup,
    control_steps: usize,
    repeats: usize,
    pybullet: Option<&Path>,
) -> Result<(), String> {
    println!(
        "A1 under the PD: dt {} s, {} solver iterations, {} substeps a control step, one thread, best of {repeats}",
        setup.engine.time_step, setup.engine.solver_iterations, setup.substeps
    );
    let trot = scenario::trot(control_steps, setup.control_dt(), 0.5);
    let stand = vec![DEFAULT_POSE; control_steps];
    let fast = fast_setup(setup);
    let mut standing = [0.0; 2];
    for (b, (build, s)) in [("pybullet-identical", setup), ("fast", &fast)]
        .into_iter()
        .enumerate()
    {
        for (name, rows) in [("stand", &stand), ("trot", &trot)] {
            let rate = control_steps_per_s(s, rows, repeats).map_err(|e| e.to_string())?;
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
    let settings = std::env::temp_dir().join(format!("gaitlab-bench-{}.yaml", std::process::id()));
    let yaml = serde_yaml_ng::to_string(setup).map_err(|e| e.to_string())?;
    crate::io::write_atomic(&settings, yaml.as_bytes()).map_err(|e| e.to_string())?;
    let out = Command::new("python3")
        .arg(script)
        .arg("--settings")
        .arg(&settings)
        .args([
            "--bench",
            &control_steps.to_string(),
            "--repeats",
            &repeats.to_string(),
        ])
        .output()
        .map_err(|e| format!("cannot run python3: {e}"))?;
    let _ = std::fs::remove_file(&settings);
    if !out.status.success() {
        return Err(format!(
            "pybullet benchmark failed: {}",
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    let line = String::from_utf8_lossy(&out.stdout);
    let json: serde_json::Value = serde_json::from_str(line.trim())
        .map_err(|e| format!("pybullet benchmark output: {e}: {line}"))?;
    let field = |k: &str| {
        json[k]
            .as_f64()
            .ok_or_else(|| format!("pybullet benchmark output lacks {k}"))
    };
    let (pb_loop, pb_engine) = (
        field("loop_control_steps_per_s")?,
        field("engine_control_steps_per_s")?,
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
