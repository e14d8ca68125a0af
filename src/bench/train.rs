//! `gaitlab bench train`: end-to-end training throughput of PPO and SAC on
//! the paper's MDP, against Stable-Baselines3 + pybullet in the same run.

use std::path::Path;
use std::process::Command;
use std::time::Instant;

use super::harness::{json_lines, machine, process_cpu_seconds};

/// Training throughput in this process, at the thread count its
/// environment sets (RAYON_NUM_THREADS; also the environment threads):
/// PPO on 2 gait environments x 2048 steps, 10 epochs, minibatch 64,
/// 256 x 256 tanh, for `ppo_steps`; SAC on 1 environment, batch 256, one
/// update per step after `sac_warmup` random steps, 256 x 256 ReLU, for
/// `sac_steps`. Everything else at gaitlab's defaults (the paper's world and
/// MDP). One JSON line per learner, as tests/sb3/train.py prints.
pub fn measure_train(ppo_steps: u64, sac_steps: u64, sac_warmup: u64) -> anyhow::Result<()> {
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
) -> anyhow::Result<()> {
    let exe = std::env::current_exe().map_err(anyhow::Error::msg)?;
    let warmup = 1000.min(sac_steps / 2);
    let settings =
        std::env::temp_dir().join(format!("gaitlab-bench-train-{}.yaml", std::process::id()));
    let yaml = serde_yaml_ng::to_string(&crate::env::EnvConfig::default().sim)
        .map_err(anyhow::Error::msg)?;
    crate::io::write_atomic(&settings, yaml.as_bytes()).map_err(anyhow::Error::msg)?;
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
    let steps = TrainSteps {
        ppo: ppo_steps,
        sac: sac_steps,
        warmup,
    };
    let result = (|| -> anyhow::Result<()> {
        for threads in [1, 2] {
            let ours = Command::new(&exe);
            let ours = json_lines(
                steps.gaitlab(ours, threads),
                "gaitlab's training measurement",
            )?;
            let theirs = match sb3 {
                Some(script) => {
                    let mut cmd = Command::new(python);
                    cmd.arg(script).arg("--settings").arg(&settings);
                    json_lines(
                        steps.sb3(cmd, threads),
                        "the SB3 reference (pip install stable-baselines3 gymnasium pybullet torch)",
                    )?
                }
                None => Vec::new(),
            };
            if let Some(v) = theirs.iter().find_map(|t| t["versions"].as_str()) {
                versions = Some(v.to_string());
            }
            for o in &ours {
                let t = theirs.iter().find(|t| t["learner"] == o["learner"]);
                report.push_str(&train_row(o, t, threads));
            }
        }
        Ok(())
    })();
    let _ = std::fs::remove_file(&settings);
    result?;
    if let Some(v) = versions {
        report.push_str(&format!("\n{v}.\n"));
    }
    super::harness::publish(&report, out)
}

/// The step counts both sides of `bench train` run.
struct TrainSteps {
    ppo: u64,
    sac: u64,
    warmup: u64,
}

impl TrainSteps {
    /// gaitlab's measuring process on `threads`.
    fn gaitlab(&self, mut cmd: Command, threads: usize) -> Command {
        cmd.args([
            "bench",
            "train",
            "--this-process",
            "--ppo-steps",
            &self.ppo.to_string(),
            "--sac-steps",
            &self.sac.to_string(),
        ])
        .env("RAYON_NUM_THREADS", threads.to_string());
        cmd
    }

    /// The SB3 script's arguments on `threads`.
    fn sb3(&self, mut cmd: Command, threads: usize) -> Command {
        cmd.args([
            "--threads",
            &threads.to_string(),
            "--ppo-steps",
            &self.ppo.to_string(),
            "--sac-steps",
            &self.sac.to_string(),
            "--sac-warmup",
            &self.warmup.to_string(),
        ])
        .env("OMP_NUM_THREADS", threads.to_string());
        cmd
    }
}

/// One learner's row: gaitlab's steps/s of wall clock and per CPU-second
/// beside SB3's (`theirs`, if measured), with the ratios.
fn train_row(o: &serde_json::Value, theirs: Option<&serde_json::Value>, threads: usize) -> String {
    let rate = |j: &serde_json::Value, key: &str| {
        j["steps"].as_f64().unwrap_or(f64::NAN) / j[key].as_f64().unwrap_or(f64::NAN)
    };
    let cell = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.0}"));
    let ratio = |a: f64, b: Option<f64>| b.map_or("-".to_string(), |b| format!("{:.2}", a / b));
    let (w, c) = (rate(o, "wall_s"), rate(o, "cpu_s"));
    let (tw, tc) = (
        theirs.map(|t| rate(t, "wall_s")),
        theirs.map(|t| rate(t, "cpu_s")),
    );
    format!(
        "| {} | {threads} | {w:.0} | {} | {} | {c:.0} | {} | {} |\n",
        o["learner"].as_str().unwrap_or("?"),
        cell(tw),
        ratio(w, tw),
        cell(tc),
        ratio(c, tc)
    )
}
