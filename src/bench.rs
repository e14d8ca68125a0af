//! Benchmarks printed by `gaitlab bench`: each prints its figures and the
//! ratio against a baseline measured in the same run.

use crate::robot::MOTORS;
use std::path::Path;
use std::process::Command;
use std::time::Instant;

use crate::env::{EnvConfig, VecEnv};
use crate::robot::scenario;
use crate::robot::{QuadrupedSim, SimSetup};
use crate::sim::SimError;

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
) -> Result<(), String> {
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

/// Runs the pybullet replay script's benchmark mode on a settings file
/// written from `setup`; returns its one-line JSON.
fn python_bench(
    script: &Path,
    setup: &SimSetup,
    args: &[&str],
) -> Result<serde_json::Value, String> {
    let settings = std::env::temp_dir().join(format!("gaitlab-bench-{}.yaml", std::process::id()));
    let yaml = serde_yaml_ng::to_string(setup).map_err(|e| e.to_string())?;
    crate::io::write_atomic(&settings, yaml.as_bytes()).map_err(|e| e.to_string())?;
    let out = Command::new("python3")
        .arg(script)
        .arg("--settings")
        .arg(&settings)
        .args(args)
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
    serde_json::from_str(line.trim()).map_err(|e| format!("pybullet benchmark output: {e}: {line}"))
}

fn json_f64(json: &serde_json::Value, key: &str) -> Result<f64, String> {
    json[key]
        .as_f64()
        .ok_or_else(|| format!("pybullet benchmark output lacks {key}"))
}

/// Control steps/s of a VecEnv of `n` standing environments (zero action,
/// auto-reset), best of `repeats`.
fn env_steps_per_s(
    config: &EnvConfig,
    n: usize,
    threads: usize,
    steps: usize,
    repeats: usize,
) -> Result<f64, String> {
    let mut best: f64 = 0.0;
    for _ in 0..repeats.max(1) {
        let mut envs = VecEnv::new(config, n, 0, threads).map_err(|e| e.to_string())?;
        envs.reset().map_err(|e| e.to_string())?;
        let actions = vec![[0.0; 12]; n];
        let start = Instant::now();
        for _ in 0..steps {
            std::hint::black_box(envs.step(&actions).map_err(|e| e.to_string())?);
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
) -> Result<(), String> {
    if n == 0 || steps == 0 || repeats == 0 {
        return Err(format!(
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

/// The measurements of `measure_learners`, by the names `only` takes.
pub const LEARNER_MEASUREMENTS: [&str; 4] = ["ppo64", "ppo512", "sac", "product"];

/// PPO update throughput and SAC updates/s with the paper-sized networks
/// (49 -> 256 -> 256 -> 12). Measures gaitlab's PPO update (minibatch 64
/// and 512), SAC update and the hidden layer's matrix product in this
/// process, at the thread count its environment sets; prints one JSON
/// line per measurement, as tests/torch/learners.py does. `only` keeps one
/// of them (a target for perf: docs/bench/profile.sh).
pub fn measure_learners(repeats: usize, only: Option<&str>) -> Result<(), String> {
    use crate::rl::ppo::IterationStats;
    use crate::rl::storage::Rollout;
    use crate::rl::{Ppo, PpoConfig, Sac, SacConfig};
    use rand::{Rng, SeedableRng};
    if let Some(o) = only.filter(|o| !LEARNER_MEASUREMENTS.contains(o)) {
        return Err(format!(
            "bench learners --only: {o:?} is none of {}",
            LEARNER_MEASUREMENTS.join(", ")
        ));
    }
    let wanted = |m: &str| only.is_none_or(|o| o == m);
    let (od, ad, batch) = (49, 12, 2048);
    let threads = std::env::var("RAYON_NUM_THREADS").unwrap_or_else(|_| "default".into());
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
    let mut rows = |n: usize| {
        (0..n)
            .map(|_| rng.gen_range(-1.0f32..1.0))
            .collect::<Vec<f32>>()
    };
    let rollout = Rollout {
        obs: rows(batch * od),
        actions: rows(batch * ad),
        logp: rows(batch),
        values: rows(batch),
        advantages: rows(batch),
        returns: rows(batch),
    };
    let transitions: Vec<(Vec<f32>, Vec<f32>, Vec<f32>)> = (0..10_000)
        .map(|_| (rows(od), rows(ad), rows(od)))
        .collect();
    for mb in [64, 512]
        .into_iter()
        .filter(|mb| wanted(&format!("ppo{mb}")))
    {
        let cfg = PpoConfig {
            hidden: vec![256, 256],
            minibatch_size: mb,
            update_epochs: 10,
            ..PpoConfig::default()
        };
        let mut best: f64 = 0.0;
        for _ in 0..repeats.max(1) {
            let mut ppo = Ppo::new(cfg.clone(), od, ad, 1, 0)?;
            let start = Instant::now();
            ppo.update(&rollout, &mut IterationStats::default())?;
            best = best.max((batch * 10) as f64 / start.elapsed().as_secs_f64());
        }
        println!(
            "{}",
            serde_json::json!({"learner": "ppo", "threads": threads, "minibatch": mb, "samples_per_s": best})
        );
    }
    if wanted("sac") {
        let cfg = SacConfig {
            learning_starts: 0,
            batch_size: 256,
            ..SacConfig::default()
        };
        let mut best: f64 = 0.0;
        for _ in 0..repeats.max(1) {
            let mut sac = Sac::new(cfg.clone(), od, ad, 1, 0)?;
            for (o, a, n) in &transitions {
                sac.buffer.push(o, a, 0.1, n, false);
            }
            let updates = 200;
            let start = Instant::now();
            for _ in 0..updates {
                sac.update()?;
            }
            best = best.max(updates as f64 / start.elapsed().as_secs_f64());
        }
        println!(
            "{}",
            serde_json::json!({"learner": "sac", "threads": threads, "batch": 256, "updates_per_s": best})
        );
    }
    if wanted("product") {
        // The hidden layer's product alone, on the kernel the learners use.
        let (a, b) = (rows(512 * 256), rows(256 * 256));
        let mut c = vec![0.0f32; 512 * 256];
        let mut best: f64 = 0.0;
        for _ in 0..repeats.max(1) {
            let start = Instant::now();
            for _ in 0..200 {
                crate::rl::mlp::gemm(512, 256, 256, &a, false, &b, false, 0.0, &mut c);
            }
            best =
                best.max(200.0 * 2.0 * 512.0 * 256.0 * 256.0 / start.elapsed().as_secs_f64() / 1e9);
        }
        println!(
            "{}",
            serde_json::json!({"learner": "product", "threads": threads, "shape": "512x256x256", "gflops": best})
        );
    }
    Ok(())
}

/// Merges one round of measurements into the best so far: a line replaces
/// its match (same learner and setting) when its figure is higher.
fn keep_best(best: &mut Vec<serde_json::Value>, round: Vec<serde_json::Value>) {
    const FIGURES: [&str; 3] = ["samples_per_s", "updates_per_s", "gflops"];
    let figure = |v: &serde_json::Value| FIGURES.iter().find_map(|f| v[f].as_f64());
    let same = |a: &serde_json::Value, b: &serde_json::Value| {
        ["learner", "minibatch", "batch", "shape"]
            .iter()
            .all(|k| a[k] == b[k])
    };
    for line in round {
        match best.iter_mut().find(|b| same(b, &line)) {
            Some(b) if figure(&line) > figure(b) => *b = line,
            Some(_) => {}
            None => best.push(line),
        }
    }
}

/// Runs a measuring process and parses its JSON lines.
fn json_lines(
    mut cmd: std::process::Command,
    what: &str,
) -> Result<Vec<serde_json::Value>, String> {
    let out = cmd.output().map_err(|e| format!("{what}: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "{what} failed: {}",
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter(|l| l.starts_with('{'))
        .map(|l| serde_json::from_str(l).map_err(|e| format!("{what}: {e}: {l}")))
        .collect()
}

/// `gaitlab bench learners`: gaitlab's updates on 1 and 2 threads (a
/// process each, RAYON_NUM_THREADS set before it starts), and with `torch`
/// the torch reference in the same run; prints (and writes to `out`) each
/// figure with its ratio to torch's.
pub fn bench_learners(
    repeats: usize,
    torch: Option<&std::path::Path>,
    python: &str,
    out: Option<&std::path::Path>,
) -> Result<(), String> {
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let cpu = machine();
    let mut report = format!(
        "# gaitlab bench learners{}\n\n{cpu}. Paper-sized networks (PPO 49 -> 256 -> \
         256 -> 12, tanh, 10 epochs of a 2048 batch; SAC 256 x 256 ReLU, batch 256, twin critics), f32 on \
         the CPU; best of {repeats} rounds, each round one measurement of gaitlab then one of torch, every \
         measurement in its own process (RAYON_NUM_THREADS for gaitlab, torch.set_num_threads for torch).\n\n\
         | learner | threads | setting | gaitlab | torch | gaitlab / torch |\n|---|---:|---|---:|---:|---:|\n",
        torch.map(|t| format!(" --torch {}", t.display())).unwrap_or_default()
    );
    let mut torch_version = None;
    let (mut ppo_512, mut product) = (None, None);
    for threads in [1, 2] {
        // Rounds alternate gaitlab and torch, one measurement each, and each
        // keeps its best: a slow spell of a shared machine hits both.
        let (mut ours, mut theirs) = (Vec::new(), Vec::new());
        for _ in 0..repeats.max(1) {
            let mut cmd = std::process::Command::new(&exe);
            cmd.args(["bench", "learners", "--this-process", "--repeats", "1"])
                .env("RAYON_NUM_THREADS", threads.to_string());
            keep_best(&mut ours, json_lines(cmd, "gaitlab's measurement")?);
            if let Some(script) = torch {
                let mut cmd = std::process::Command::new(python);
                cmd.arg(script)
                    .args(["--threads", &threads.to_string(), "--repeats", "1"])
                    .env("OMP_NUM_THREADS", threads.to_string());
                keep_best(
                    &mut theirs,
                    json_lines(cmd, "the torch reference (pip install torch)")?,
                );
            }
        }
        torch_version = torch_version.or_else(|| {
            theirs
                .first()
                .and_then(|t| t["torch"].as_str().map(String::from))
        });
        for o in &ours {
            let learner = o["learner"].as_str().unwrap_or("?");
            let (key, setting, unit) = match learner {
                "ppo" => (
                    "minibatch",
                    format!("minibatch {}", o["minibatch"]),
                    "samples_per_s",
                ),
                "product" => ("shape", "512 x 256 x 256".to_string(), "gflops"),
                _ => ("batch", format!("batch {}", o["batch"]), "updates_per_s"),
            };
            let ref_value = theirs
                .iter()
                .find(|t| t["learner"] == o["learner"] && t[key] == o[key])
                .and_then(|t| t[unit].as_f64());
            let ours_value = o[unit].as_f64().unwrap_or(f64::NAN);
            let (t, ratio) = match ref_value {
                Some(v) => (format!("{v:.0}"), format!("{:.2}", ours_value / v)),
                None => ("-".into(), "-".into()),
            };
            let unit_name = match learner {
                "product" => "matrix product (GFLOP/s)".to_string(),
                _ => format!(
                    "{learner} ({})",
                    unit.replace('_', " ").replace(" per s", "/s")
                ),
            };
            report.push_str(&format!(
                "| {unit_name} | {threads} | {setting} | {ours_value:.0} | {t} | {ratio} |\n"
            ));
            if learner == "ppo" && o["minibatch"] == 512 && threads == 1 {
                ppo_512 = Some((ours_value, ref_value));
            }
            if learner == "product" && threads == 1 {
                product = Some((ours_value, ref_value));
            }
        }
    }
    // What the products allow: an update can go no faster than its matrix
    // products at the rate the kernel reaches on the hidden layer's shape.
    if let (Some((ours, Some(theirs))), Some((kernel, Some(torch_kernel)))) = (ppo_512, product) {
        let flops = crate::rl::mlp::flops_per_row(&[49, 256, 256, 12])
            + crate::rl::mlp::flops_per_row(&[49, 256, 256, 1]);
        report.push_str(&format!(
            "\nThe ceiling (1 thread, minibatch 512): a PPO sample-epoch is {:.2} MFLOP (actor and critic, \
             forward and backward). gaitlab's update runs at {:.0} GFLOP/s against its matrix kernel's {kernel:.0} \
             on the hidden layer's shape, torch's at {:.0} against its kernel's {torch_kernel:.0}. With every \
             operation a matrix product at the kernel's rate, gaitlab would reach {:.0} samples/s, {:.2}x \
             torch's update; 2x torch needs {:.0} GFLOP/s, {:.2}x gaitlab's kernel and {:.2}x torch's.\n",
            flops / 1e6,
            ours * flops / 1e9,
            theirs * flops / 1e9,
            kernel * 1e9 / flops,
            kernel * 1e9 / flops / theirs,
            2.0 * theirs * flops / 1e9,
            2.0 * theirs * flops / 1e9 / kernel,
            2.0 * theirs * flops / 1e9 / torch_kernel,
        ));
    }
    if let Some(v) = torch_version {
        report.push_str(&format!("\ntorch {v}.\n"));
    }
    print!("{report}");
    if let Some(path) = out {
        crate::io::write_user_path(path, report.as_bytes())
            .map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(())
}

/// The CPU model and how many logical CPUs this process may use.
fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
    format!("{cpu}, {cpus} logical CPUs")
}

/// CPU seconds of this process, every thread (utime + stime of
/// /proc/self/stat, in Linux's USER_HZ of 100).
fn process_cpu_seconds() -> Result<f64, String> {
    let stat =
        std::fs::read_to_string("/proc/self/stat").map_err(|e| format!("/proc/self/stat: {e}"))?;
    let fields: Vec<&str> = stat
        .rsplit_once(')')
        .map(|(_, rest)| rest.split_whitespace().collect())
        .unwrap_or_default();
    let tick = |i: usize| -> Result<f64, String> {
        fields
            .get(i)
            .and_then(|f| f.parse::<f64>().ok())
            .ok_or_else(|| format!("/proc/self/stat: no field {}", i + 3))
    };
    // Fields 14 and 15 (utime, stime); `fields` starts at field 3.
    Ok((tick(11)? + tick(12)?) / 100.0)
}

/// Training throughput in this process, at the thread count its
/// environment sets (RAYON_NUM_THREADS; also the environment threads):
/// PPO on 2 gait environments x 2048 steps, 10 epochs, minibatch 64,
/// 256 x 256 tanh, for `ppo_steps`; SAC on 1 environment, batch 256, one
/// update per step after `sac_warmup` random steps, 256 x 256 ReLU, for
/// `sac_steps`. Everything else at gaitlab's defaults (the paper's world and
/// MDP). One JSON line per learner, as tests/sb3/train.py prints.
pub fn measure_train(ppo_steps: u64, sac_steps: u64, sac_warmup: u64) -> Result<(), String> {
    use crate::env::rl_adapter::GaitVecEnv;
    use crate::env::{EnvConfig, OBS_DIM};
    use crate::rl::{Ppo, PpoConfig, Sac, SacConfig};
    let threads = rayon::current_num_threads();
    let config = EnvConfig::default();
    let line = |learner: &str, steps: u64, wall: f64, cpu: f64| {
        println!(
            "{}",
            serde_json::json!({"learner": learner, "threads": threads, "steps": steps, "wall_s": wall, "cpu_s": cpu})
        );
    };
    let mut env = GaitVecEnv::new(config.clone(), 2, threads)?;
    let ppo_config = PpoConfig {
        hidden: vec![256, 256],
        num_steps: 2048,
        minibatch_size: 64,
        update_epochs: 10,
        total_steps: ppo_steps,
        ..PpoConfig::default()
    };
    let mut ppo = Ppo::new(ppo_config, OBS_DIM, 12, 2, 0)?;
    let (wall, cpu) = (Instant::now(), process_cpu_seconds()?);
    ppo.begin(&mut env, 0)?;
    while ppo.progress.global_step < ppo_steps {
        ppo.iterate(&mut env)?;
    }
    line(
        "ppo",
        ppo.progress.global_step,
        wall.elapsed().as_secs_f64(),
        process_cpu_seconds()? - cpu,
    );
    drop(env);
    let mut env = GaitVecEnv::new(config, 1, 1)?;
    let sac_config = SacConfig {
        hidden: vec![256, 256],
        batch_size: 256,
        learning_starts: sac_warmup,
        updates_per_step: 1.0,
        ..SacConfig::default()
    };
    let mut sac = Sac::new(sac_config, OBS_DIM, 12, 1, 0)?;
    let (wall, cpu) = (Instant::now(), process_cpu_seconds()?);
    sac.begin(&mut env, 0)?;
    while sac.progress.global_step < sac_steps {
        sac.step(&mut env)?;
    }
    line(
        "sac",
        sac.progress.global_step,
        wall.elapsed().as_secs_f64(),
        process_cpu_seconds()? - cpu,
    );
    Ok(())
}

/// `gaitlab bench train`: end-to-end training throughput (environment
/// steps with the updates they pay for) of gaitlab's PPO and SAC on the
/// paper's MDP, on 1 and 2 threads (a process each), and with `sb3` the
/// Stable-Baselines3 + pybullet script on the same MDP in the same run;
/// prints steps/s of wall clock and per CPU-second (per core) with ratios.
pub fn bench_train(
    sb3: Option<&Path>,
    python: &str,
    out: Option<&Path>,
    ppo_steps: u64,
    sac_steps: u64,
) -> Result<(), String> {
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let warmup = 1000.min(sac_steps / 2);
    let settings =
        std::env::temp_dir().join(format!("gaitlab-bench-train-{}.yaml", std::process::id()));
    let yaml = serde_yaml_ng::to_string(&crate::env::EnvConfig::default().sim)
        .map_err(|e| e.to_string())?;
    crate::io::write_atomic(&settings, yaml.as_bytes()).map_err(|e| e.to_string())?;
    let mut report = format!(
        "# gaitlab bench train{}\n\n{}. End-to-end training on the paper's MDP (default world, eq. 5-8 reward, 600-step \
         episodes), environment steps with their updates: PPO with 2 envs x 2048 steps, 10 epochs, minibatch 64, \
         256 x 256 tanh, {ppo_steps} steps; SAC with 1 env, batch 256, one update per step after {warmup} random \
         steps, 256 x 256 ReLU, {sac_steps} steps. Each thread count in its own process (gaitlab: \
         RAYON_NUM_THREADS and the environment threads; SB3: torch.set_num_threads). Per core = steps per \
         CPU-second of the whole process.\n\n\
         | learner | threads | gaitlab steps/s | SB3 steps/s | ratio | gaitlab steps/CPU-s | SB3 steps/CPU-s | ratio per core |\n\
         |---|---:|---:|---:|---:|---:|---:|---:|\n",
        sb3.map(|s| format!(" --sb3 {}", s.display())).unwrap_or_default(),
        machine()
    );
    let mut versions = None;
    let result = (|| -> Result<(), String> {
        for threads in [1, 2] {
            let mut ours = Command::new(&exe);
            ours.args([
                "bench",
                "train",
                "--this-process",
                "--ppo-steps",
                &ppo_steps.to_string(),
                "--sac-steps",
                &sac_steps.to_string(),
            ])
            .env("RAYON_NUM_THREADS", threads.to_string());
            let ours = json_lines(ours, "gaitlab's training measurement")?;
            let theirs = match sb3 {
                Some(script) => {
                    let mut cmd = Command::new(python);
                    cmd.arg(script)
                        .arg("--settings")
                        .arg(&settings)
                        .args([
                            "--threads",
                            &threads.to_string(),
                            "--ppo-steps",
                            &ppo_steps.to_string(),
                            "--sac-steps",
                            &sac_steps.to_string(),
                            "--sac-warmup",
                            &warmup.to_string(),
                        ])
                        .env("OMP_NUM_THREADS", threads.to_string());
                    json_lines(cmd, "the SB3 reference (pip install stable-baselines3 gymnasium pybullet torch)")?
                }
                None => Vec::new(),
            };
            if let Some(v) = theirs.iter().find_map(|t| t["versions"].as_str()) {
                versions = Some(v.to_string());
            }
            for o in &ours {
                let rate = |j: &serde_json::Value, key: &str| {
                    j["steps"].as_f64().unwrap_or(f64::NAN) / j[key].as_f64().unwrap_or(f64::NAN)
                };
                let t = theirs.iter().find(|t| t["learner"] == o["learner"]);
                let cell = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.0}"));
                let ratio =
                    |a: f64, b: Option<f64>| b.map_or("-".to_string(), |b| format!("{:.2}", a / b));
                let (w, c) = (rate(o, "wall_s"), rate(o, "cpu_s"));
                let (tw, tc) = (t.map(|t| rate(t, "wall_s")), t.map(|t| rate(t, "cpu_s")));
                report.push_str(&format!(
                    "| {} | {threads} | {w:.0} | {} | {} | {c:.0} | {} | {} |\n",
                    o["learner"].as_str().unwrap_or("?"),
                    cell(tw),
                    ratio(w, tw),
                    cell(tc),
                    ratio(c, tc)
                ));
            }
        }
        Ok(())
    })();
    let _ = std::fs::remove_file(&settings);
    result?;
    if let Some(v) = versions {
        report.push_str(&format!("\n{v}.\n"));
    }
    print!("{report}");
    if let Some(path) = out {
        crate::io::write_user_path(path, report.as_bytes())
            .map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(())
}

/// `gaitlab bench scaling`: how a machine's cores are best spent on an
/// experiment's jobs. Runs `algorithm` of `file` for `steps` learner steps
/// (its evaluation and ES schedule as the file says) as one job on one
/// thread, one job on every core, and one job per core side by side, and
/// prints learner steps/s of the whole machine for each layout with the
/// speed-up over one job on one thread.
pub fn bench_scaling(
    file: &Path,
    algorithm: &str,
    steps: u64,
    out: Option<&Path>,
) -> Result<(), String> {
    use crate::experiment::{runner, Algorithm, ExperimentConfig};
    let base = ExperimentConfig::from_file(file).map_err(|e| e.to_string())?;
    let algorithm: Algorithm = serde_yaml_ng::from_str(algorithm)
        .map_err(|e| format!("bench scaling: algorithm '{algorithm}': {e}"))?;
    let cores = runner::available_cores();
    let root = std::env::temp_dir().join(format!("gaitlab-bench-scaling-{}", std::process::id()));
    let mut report = format!(
        "# gaitlab bench scaling {} --algorithm {} --steps {steps}\n\n\
         {} jobs of `{}` for {steps} learner steps each (its evaluations and ES phases as the file \
         sets them), on this machine's {cores} cores in three layouts. Steps/s = learner steps of all \
         jobs over the wall clock of the layout.\n\n\
         | layout | jobs | threads per job | wall s | steps/s (machine) | vs one job on one thread |\n\
         |---|---:|---:|---:|---:|---:|\n",
        file.display(),
        algorithm.name(),
        algorithm.name(),
        file.display()
    );
    let layouts = [
        ("one job, one thread", 1usize, 1usize),
        ("one job, every core", 1, cores),
        ("one job per core", cores, 1),
    ];
    let mut baseline = None;
    let mut rates = Vec::new();
    let result = (|| -> Result<(), String> {
        for (name, jobs, threads) in layouts {
            let mut cfg = base.clone();
            cfg.name = format!("scaling_{jobs}x{threads}");
            cfg.results = root.clone();
            cfg.archive = None;
            cfg.algorithms = vec![algorithm];
            cfg.budgets.clear();
            cfg.total_steps = steps;
            cfg.seeds = (1..=jobs as u64).collect();
            cfg.parallel_jobs = jobs;
            let started = Instant::now();
            let options = runner::RunOptions {
                threads: Some(threads),
                restart: false,
            };
            let records =
                runner::run_jobs(&cfg, &cfg.jobs(), &options).map_err(|e| e.to_string())?;
            let wall = started.elapsed().as_secs_f64();
            let total: u64 = records.iter().map(|r| r.learner_steps).sum();
            let rate = total as f64 / wall;
            let base_rate = *baseline.get_or_insert(rate);
            rates.push(rate);
            report.push_str(&format!(
                "| {name} | {jobs} | {threads} | {wall:.1} | {rate:.0} | {:.2} |\n",
                rate / base_rate
            ));
        }
        Ok(())
    })();
    let _ = std::fs::remove_dir_all(&root);
    result?;
    let alone = if rates[1] > rates[0] {
        "so a job alone takes them all (`threads_per_job` unset)"
    } else {
        "so a job alone is no faster on them: set `threads_per_job: 1`"
    };
    let many = if rates[2] >= rates[1] {
        "so a sweep runs one job per core (`parallel_jobs` = the core count)"
    } else {
        "so a sweep runs its jobs one at a time on every core (`parallel_jobs: 1`)"
    };
    report.push_str(&format!(
        "\nA job alone: every core gives {:.2}x one core, {alone}. Many jobs: one job per core gives \
         {:.2}x one job on every core, {many}.\n",
        rates[1] / rates[0],
        rates[2] / rates[1],
    ));
    print!("{report}");
    if let Some(path) = out {
        crate::io::write_user_path(path, report.as_bytes())
            .map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(())
}

/// Peak resident memory of this process so far (VmHWM), bytes.
fn peak_rss() -> Result<u64, String> {
    let text = std::fs::read_to_string("/proc/self/status")
        .map_err(|e| format!("/proc/self/status: {e}"))?;
    let line = text
        .lines()
        .find(|l| l.starts_with("VmHWM:"))
        .ok_or("/proc/self/status has no VmHWM")?;
    let kb: u64 = line
        .split_whitespace()
        .nth(1)
        .and_then(|v| v.parse().ok())
        .ok_or_else(|| format!("cannot read '{line}'"))?;
    Ok(kb * 1024)
}

/// One phase of `bench memory`, in this process: a SAC learner at the
/// sweep's sizes (A1 observation and action, 256 x 256) with its replay
/// buffer filled with `rows` transitions, then `save` (streamed, as gaitlab
/// writes checkpoints), `tensor` (the buffer copied into a safetensors
/// tensor, as before 2026-12-16) or `resume` (load what `save` wrote and
/// update). Prints one JSON line.
pub fn measure_memory(phase: &str, dir: &Path, rows: usize) -> Result<(), String> {
    use crate::rl::{Sac, SacConfig};
    use rand::{Rng, SeedableRng};
    let (od, ad) = (crate::env::OBS_DIM, 12);
    let cfg = SacConfig {
        learning_starts: 0,
        buffer_size: rows,
        ..SacConfig::default()
    };
    let start_rss = peak_rss()?;
    let updates = 20;
    let mut sac = match phase {
        "save" | "tensor" => {
            let mut sac = Sac::new(cfg, od, ad, 1, 0).map_err(|e| e.to_string())?;
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
            let mut row = |n: usize| {
                (0..n)
                    .map(|_| rng.gen_range(-1.0f32..1.0))
                    .collect::<Vec<f32>>()
            };
            for _ in 0..rows {
                let (o, a, n) = (row(od), row(ad), row(od));
                sac.buffer.push(&o, &a, 0.1, &n, false);
            }
            sac
        }
        "resume" => Sac::load(dir, 1).map_err(|e| e.to_string())?.0,
        other => return Err(format!("bench memory: unknown phase '{other}'")),
    };
    let filled_rss = peak_rss()?;
    for _ in 0..updates {
        sac.update().map_err(|e| e.to_string())?;
    }
    match phase {
        "save" => sac
            .save(dir, serde_json::json!({}))
            .map_err(|e| e.to_string())?,
        "tensor" => {
            let w = sac.buffer.row_width();
            let data = sac.buffer.as_slice();
            let t = crate::rl::tensors::Array::new(&[data.len() / w, w], data);
            let tensors = crate::rl::tensors::Tensors::from([("replay".to_string(), t)]);
            crate::io::create_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
            crate::rl::tensors::save(&tensors, &dir.join("replay.safetensors"))
                .map_err(|e| e.to_string())?;
        }
        _ => {}
    }
    let buffer = (4 * sac.buffer.as_slice().len()) as u64;
    println!(
        "{}",
        serde_json::json!({
            "phase": phase, "rows": rows, "buffer_bytes": buffer,
            "start_rss": start_rss, "filled_rss": filled_rss, "peak_rss": peak_rss()?,
        })
    );
    Ok(())
}

/// `gaitlab bench memory`: peak RSS of a SAC learner with a full replay
/// buffer while it checkpoints (streamed) and resumes, against the copy
/// into a tensor that checkpoints made before, each phase in its own
/// process; the ratio is peak RSS over (buffer + networks and optimiser
/// state, the checkpoint's tensors).
pub fn bench_memory(rows: usize, out: Option<&Path>) -> Result<(), String> {
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let dir = std::env::temp_dir().join(format!("gaitlab-bench-memory-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let run = |phase: &str, at: &Path| -> Result<serde_json::Value, String> {
        let mut cmd = Command::new(&exe);
        cmd.args([
            "bench",
            "memory",
            "--phase",
            phase,
            "--rows",
            &rows.to_string(),
            "--dir",
        ])
        .arg(at);
        json_lines(cmd, &format!("bench memory --phase {phase}"))?
            .pop()
            .ok_or_else(|| format!("bench memory --phase {phase}: no figures"))
    };
    let save = run("save", &dir.join("checkpoint"))?;
    let resume = run("resume", &dir.join("checkpoint"))?;
    let tensor = run("tensor", &dir.join("tensor"))?;
    let networks = std::fs::metadata(dir.join("checkpoint").join(crate::rl::checkpoint::WEIGHTS))
        .map_err(|e| e.to_string())?
        .len();
    let _ = std::fs::remove_dir_all(&dir);
    let mb = |v: &serde_json::Value, k: &str| v[k].as_f64().unwrap_or(f64::NAN) / 1e6;
    let buffer = save["buffer_bytes"].as_f64().unwrap_or(f64::NAN);
    let bound = buffer + networks as f64;
    let mut report = format!(
        "# gaitlab bench memory --rows {rows}\n\n\
         A SAC learner at the sweep's sizes (A1: 49-D observation, 12-D action; 256 x 256; batch 256) \
         with its replay buffer full ({rows} rows of {} floats, filled with random transitions), each phase in \
         its own process; peak RSS is the kernel's VmHWM. \"Networks\" is the checkpoint's tensors (weights, \
         targets, Adam moments): {:.1} MB. The target: peak <= 1.2 x (buffer + networks).\n\n\
         | phase | buffer (MB) | RSS at start (MB) | peak RSS (MB) | peak / (buffer + networks) |\n\
         |---|---:|---:|---:|---:|\n",
        2 * crate::env::OBS_DIM + 12 + 2,
        networks as f64 / 1e6
    );
    for (name, v) in [
        (
            "fill, 20 updates, checkpoint (streamed: this gaitlab)",
            &save,
        ),
        ("resume from it, 20 updates", &resume),
        (
            "fill, 20 updates, buffer copied into a tensor and saved (before 2026-12-16)",
            &tensor,
        ),
    ] {
        report += &format!(
            "| {name} | {:.1} | {:.1} | {:.1} | {:.2} |\n",
            mb(v, "buffer_bytes"),
            mb(v, "start_rss"),
            mb(v, "peak_rss"),
            v["peak_rss"].as_f64().unwrap_or(f64::NAN) / bound
        );
    }
    print!("{report}");
    if let Some(out) = out {
        crate::io::write_user_path(out, report.as_bytes())
            .map_err(|e| format!("{}: {e}", out.display()))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::keep_best;
    use serde_json::json;

    #[test]
    fn rounds_keep_each_settings_best_figure() {
        let mut best = Vec::new();
        keep_best(
            &mut best,
            vec![
                json!({"learner": "ppo", "minibatch": 64, "samples_per_s": 10.0}),
                json!({"learner": "ppo", "minibatch": 512, "samples_per_s": 30.0}),
            ],
        );
        keep_best(
            &mut best,
            vec![
                json!({"learner": "ppo", "minibatch": 64, "samples_per_s": 12.0}),
                json!({"learner": "ppo", "minibatch": 512, "samples_per_s": 20.0}),
                json!({"learner": "sac", "batch": 256, "updates_per_s": 5.0}),
            ],
        );
        let figures: Vec<f64> = best
            .iter()
            .map(|b| {
                b["samples_per_s"]
                    .as_f64()
                    .or(b["updates_per_s"].as_f64())
                    .unwrap()
            })
            .collect();
        assert_eq!(figures, vec![12.0, 30.0, 5.0]);
    }
}
