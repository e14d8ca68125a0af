//! `gaitlab bench env`: the gait environment's control steps/s on one and
//! two threads, against pybullet's Python env loop in the same run.

use std::path::Path;
use std::time::Instant;

use crate::env::{EnvConfig, VecEnv};

use super::harness::{json_f64, python_bench};

/// Control steps/s of a VecEnv of `n` standing environments (zero action,
/// auto-reset), best of `repeats`.
fn env_steps_per_s(
    config: &EnvConfig,
    n: usize,
    threads: usize,
    steps: usize,
    repeats: usize,
) -> anyhow::Result<f64> {
    let mut best: f64 = 0.0;
    for _ in 0..repeats.max(1) {
        let mut envs = VecEnv::new(config, n, 0, threads).map_err(anyhow::Error::msg)?;
        envs.reset().map_err(anyhow::Error::msg)?;
        let actions = vec![[0.0; 12]; n];
        let start = Instant::now();
        for _ in 0..steps {
            std::hint::black_box(envs.step(&actions).map_err(anyhow::Error::msg)?);
        }
        best = best.max((steps * n) as f64 / start.elapsed().as_secs_f64());
    }
    Ok(best)
}

/// The gait environment: control steps/s on one thread and on two, and
/// with `pybullet`, the same work in pybullet's Python loop, with ratios.
pub fn bench_env(
    config: &EnvConfig,
    n: usize,
    steps: usize,
    repeats: usize,
    pybullet: Option<&Path>,
) -> anyhow::Result<()> {
    if n == 0 || steps == 0 || repeats == 0 {
        return Err(anyhow::anyhow!(
            "bench env: --envs, --steps and --repeats must be >= 1, got {n}, {steps}, {repeats}"
        ));
    }
    println!("GaitEnv, {n} environments standing (zero action, auto-reset), {steps} steps each, best of {repeats}");
    let one = env_steps_per_s(config, n, 1, steps, repeats)?;
    let two = env_steps_per_s(config, n, 2, steps, repeats)?;
    println!("gaitlab 1 thread : {one:8.0} control steps/s");
    println!(
        "gaitlab 2 threads: {two:8.0} control steps/s   scaling {:.2}x",
        two / one
    );
    if let Some(script) = pybullet {
        let json = python_bench(
            script,
            &config.sim,
            &[
                "--bench-env",
                &steps.to_string(),
                "--repeats",
                &repeats.to_string(),
            ],
        )?;
        let pb = json_f64(&json, "env_control_steps_per_s")?;
        println!("pybullet Python env loop, 1 core: {pb:8.0} control steps/s");
        println!("ratio gaitlab / pybullet per core: {:.2}x", one / pb);
    }
    Ok(())
}
