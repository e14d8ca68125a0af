//! `gaitlab bench learners`: PPO's and SAC's updates with the paper-sized
//! networks, against the torch reference in the same run.

use std::time::Instant;

use super::harness::{json_lines, keep_best, machine};

/// The measurements of `measure_learners`, by the names `only` takes.
pub const LEARNER_MEASUREMENTS: [&str; 4] = ["ppo64", "ppo512", "sac", "product"];

/// PPO update throughput and SAC updates/s with the paper-sized networks
/// (49 -> 256 -> 256 -> 12). Measures gaitlab's PPO update (minibatch 64
/// and 512), SAC update and the hidden layer's matrix product in this
/// process, at the thread count its environment sets; prints one JSON
/// line per measurement, as tests/torch/learners.py does. `only` keeps one
/// of them (a target for perf: docs/bench/profile.sh).
pub fn measure_learners(repeats: usize, only: Option<&str>) -> anyhow::Result<()> {
    use crate::rl::storage::Rollout;
    use rand::{Rng, SeedableRng};
    if let Some(o) = only.filter(|o| !LEARNER_MEASUREMENTS.contains(o)) {
        return Err(anyhow::anyhow!(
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
    let transitions: Vec<Transition> = (0..10_000)
        .map(|_| (rows(od), rows(ad), rows(od)))
        .collect();
    let repeats = repeats.max(1);
    for mb in [64, 512]
        .into_iter()
        .filter(|mb| wanted(&format!("ppo{mb}")))
    {
        let best = ppo_samples_per_s(&rollout, (od, ad), mb, repeats)?;
        println!(
            "{}",
            serde_json::json!({"learner": "ppo", "threads": threads, "minibatch": mb, "samples_per_s": best})
        );
    }
    if wanted("sac") {
        let best = sac_updates_per_s(&transitions, (od, ad), repeats)?;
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
        for _ in 0..repeats {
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

/// A replay transition of the SAC measurement: observation, action, next
/// observation.
type Transition = (Vec<f32>, Vec<f32>, Vec<f32>);

/// The best of `repeats` PPO updates (10 epochs of the rollout, minibatch
/// `mb`), in samples per second.
fn ppo_samples_per_s(
    rollout: &crate::rl::storage::Rollout,
    (od, ad): (usize, usize),
    mb: usize,
    repeats: usize,
) -> anyhow::Result<f64> {
    use crate::rl::ppo::IterationStats;
    let cfg = crate::rl::PpoConfig {
        hidden: vec![256, 256],
        minibatch_size: mb,
        update_epochs: 10,
        ..crate::rl::PpoConfig::default()
    };
    let mut best: f64 = 0.0;
    for _ in 0..repeats {
        let mut ppo = crate::rl::Ppo::new(cfg.clone(), od, ad, 1, 0)?;
        let start = Instant::now();
        ppo.update(rollout, &mut IterationStats::default())?;
        best = best.max((rollout.len() * 10) as f64 / start.elapsed().as_secs_f64());
    }
    Ok(best)
}

/// The best of `repeats` rounds of 200 SAC updates (batch 256) on a buffer
/// of `transitions`, in updates per second.
fn sac_updates_per_s(
    transitions: &[Transition],
    (od, ad): (usize, usize),
    repeats: usize,
) -> anyhow::Result<f64> {
    let cfg = crate::rl::SacConfig {
        learning_starts: 0,
        batch_size: 256,
        ..crate::rl::SacConfig::default()
    };
    let mut best: f64 = 0.0;
    for _ in 0..repeats {
        let mut sac = crate::rl::Sac::new(cfg.clone(), od, ad, 1, 0)?;
        for (o, a, n) in transitions {
            sac.buffer.push(o, a, 0.1, n, false);
        }
        let updates = 200;
        let start = Instant::now();
        for _ in 0..updates {
            sac.update()?;
        }
        best = best.max(updates as f64 / start.elapsed().as_secs_f64());
    }
    Ok(best)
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
) -> anyhow::Result<()> {
    let exe = std::env::current_exe().map_err(anyhow::Error::msg)?;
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
        let (ours, theirs) = learner_rounds(&exe, torch, python, threads, repeats)?;
        torch_version = torch_version.or_else(|| {
            theirs
                .first()
                .and_then(|t| t["torch"].as_str().map(String::from))
        });
        for o in &ours {
            let (line, ours_value, ref_value) = learner_row(o, &theirs, threads);
            report.push_str(&line);
            let learner = o["learner"].as_str().unwrap_or("?");
            if learner == "ppo" && o["minibatch"] == 512 && threads == 1 {
                ppo_512 = Some((ours_value, ref_value));
            }
            if learner == "product" && threads == 1 {
                product = Some((ours_value, ref_value));
            }
        }
    }
    if let (Some((ours, Some(theirs))), Some((kernel, Some(torch_kernel)))) = (ppo_512, product) {
        report.push_str(&ceiling(ours, theirs, kernel, torch_kernel));
    }
    if let Some(v) = torch_version {
        report.push_str(&format!("\ntorch {v}.\n"));
    }
    super::harness::publish(&report, out)
}

/// `repeats` rounds on `threads`, alternating gaitlab and torch, one
/// measurement each, each keeping its best (a slow spell of a shared
/// machine hits both); gaitlab's and torch's JSON lines.
fn learner_rounds(
    exe: &std::path::Path,
    torch: Option<&std::path::Path>,
    python: &str,
    threads: usize,
    repeats: usize,
) -> anyhow::Result<(Vec<serde_json::Value>, Vec<serde_json::Value>)> {
    let (mut ours, mut theirs) = (Vec::new(), Vec::new());
    for _ in 0..repeats.max(1) {
        let mut cmd = std::process::Command::new(exe);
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
    Ok((ours, theirs))
}

/// One measurement's table row beside torch's same measurement (if any);
/// the row, gaitlab's figure and torch's.
fn learner_row(
    o: &serde_json::Value,
    theirs: &[serde_json::Value],
    threads: usize,
) -> (String, f64, Option<f64>) {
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
    let line =
        format!("| {unit_name} | {threads} | {setting} | {ours_value:.0} | {t} | {ratio} |\n");
    (line, ours_value, ref_value)
}

/// What the products allow: an update can go no faster than its matrix
/// products at the rate the kernel reaches on the hidden layer's shape
/// (PPO minibatch 512 samples/s and kernel GFLOP/s, gaitlab's and torch's,
/// on 1 thread).
fn ceiling(ours: f64, theirs: f64, kernel: f64, torch_kernel: f64) -> String {
    let flops = crate::rl::mlp::flops_per_row(&[49, 256, 256, 12])
        + crate::rl::mlp::flops_per_row(&[49, 256, 256, 1]);
    format!(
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
    )
}
