//! `gaitlab bench memory`: peak memory of a SAC learner with a full replay
//! buffer while it checkpoints and resumes.

use std::path::Path;
use std::process::Command;

use super::harness::{json_lines, peak_rss};

/// One phase of `bench memory`, in this process: a SAC learner at the
/// sweep's sizes (A1 observation and action, 256 x 256) with its replay
/// buffer filled with `rows` transitions, then `save` (streamed, as gaitlab
/// writes checkpoints), `tensor` (the buffer copied into a safetensors
/// tensor, as before 2026-12-16) or `resume` (load what `save` wrote and
/// update). Prints one JSON line.
pub fn measure_memory(phase: &str, dir: &Path, rows: usize) -> anyhow::Result<()> {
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
            let mut sac = Sac::new(cfg, od, ad, 1, 0).map_err(anyhow::Error::msg)?;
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
        "resume" => Sac::load(dir, 1).map_err(anyhow::Error::msg)?.0,
        other => return Err(anyhow::anyhow!("bench memory: unknown phase '{other}'")),
    };
    let filled_rss = peak_rss()?;
    for _ in 0..updates {
        sac.update().map_err(anyhow::Error::msg)?;
    }
    match phase {
        "save" => sac
            .save(dir, serde_json::json!({}))
            .map_err(anyhow::Error::msg)?,
        "tensor" => {
            let w = sac.buffer.row_width();
            let data = sac.buffer.as_slice();
            let t = crate::rl::tensors::Array::new(&[data.len() / w, w], data);
            let tensors = crate::rl::tensors::Tensors::from([("replay".to_string(), t)]);
            crate::io::create_dir(dir).map_err(|e| anyhow::anyhow!("{}: {e}", dir.display()))?;
            crate::rl::tensors::save(&tensors, &dir.join("replay.safetensors"))
                .map_err(anyhow::Error::msg)?;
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
pub fn bench_memory(rows: usize, out: Option<&Path>) -> anyhow::Result<()> {
    let exe = std::env::current_exe().map_err(anyhow::Error::msg)?;
    let dir = std::env::temp_dir().join(format!("gaitlab-bench-memory-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let run = |phase: &str, at: &Path| -> anyhow::Result<serde_json::Value> {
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
            .ok_or_else(|| anyhow::anyhow!("bench memory --phase {phase}: no figures"))
    };
    let save = run("save", &dir.join("checkpoint"))?;
    let resume = run("resume", &dir.join("checkpoint"))?;
    let tensor = run("tensor", &dir.join("tensor"))?;
    let networks = std::fs::metadata(dir.join("checkpoint").join(crate::rl::checkpoint::WEIGHTS))
        .map_err(anyhow::Error::msg)?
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
    super::harness::publish(&report, out)
}
