//! What the benchmarks share: running a measuring process (this binary,
//! pybullet's replay script) and reading its JSON lines, keeping the best
//! round, and reading the machine (CPU model, CPU seconds, peak memory).

use std::path::Path;
use std::process::Command;

use crate::robot::SimSetup;

/// Runs the pybullet replay script's benchmark mode on a settings file
/// written from `setup`; returns its one-line JSON.
pub(super) fn python_bench(
    script: &Path,
    setup: &SimSetup,
    args: &[&str],
) -> anyhow::Result<serde_json::Value> {
    let settings = std::env::temp_dir().join(format!("gaitlab-bench-{}.yaml", std::process::id()));
    let yaml = serde_yaml_ng::to_string(setup).map_err(anyhow::Error::msg)?;
    crate::io::write_atomic(&settings, yaml.as_bytes()).map_err(anyhow::Error::msg)?;
    let out = Command::new("python3")
        .arg(script)
        .arg("--settings")
        .arg(&settings)
        .args(args)
        .output()
        .map_err(|e| anyhow::anyhow!("cannot run python3: {e}"))?;
    let _ = std::fs::remove_file(&settings);
    if !out.status.success() {
        return Err(anyhow::anyhow!(
            "pybullet benchmark failed: {}",
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    let line = String::from_utf8_lossy(&out.stdout);
    serde_json::from_str(line.trim())
        .map_err(|e| anyhow::anyhow!("pybullet benchmark output: {e}: {line}"))
}

pub(super) fn json_f64(json: &serde_json::Value, key: &str) -> anyhow::Result<f64> {
    json[key]
        .as_f64()
        .ok_or_else(|| anyhow::anyhow!("pybullet benchmark output lacks {key}"))
}

/// Merges one round of measurements into the best so far: a line replaces
/// its match (same learner and setting) when its figure is higher.
pub(super) fn keep_best(best: &mut Vec<serde_json::Value>, round: Vec<serde_json::Value>) {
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
pub(super) fn json_lines(
    mut cmd: std::process::Command,
    what: &str,
) -> anyhow::Result<Vec<serde_json::Value>> {
    let out = cmd.output().map_err(|e| anyhow::anyhow!("{what}: {e}"))?;
    if !out.status.success() {
        return Err(anyhow::anyhow!(
            "{what} failed: {}",
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter(|l| l.starts_with('{'))
        .map(|l| serde_json::from_str(l).map_err(|e| anyhow::anyhow!("{what}: {e}: {l}")))
        .collect()
}

/// The CPU model and how many logical CPUs this process may use.
pub(super) fn machine() -> String {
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
pub(super) fn process_cpu_seconds() -> anyhow::Result<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat")
        .map_err(|e| anyhow::anyhow!("/proc/self/stat: {e}"))?;
    let fields: Vec<&str> = stat
        .rsplit_once(')')
        .map(|(_, rest)| rest.split_whitespace().collect())
        .unwrap_or_default();
    let tick = |i: usize| -> anyhow::Result<f64> {
        fields
            .get(i)
            .and_then(|f| f.parse::<f64>().ok())
            .ok_or_else(|| anyhow::anyhow!("/proc/self/stat: no field {}", i + 3))
    };
    // Fields 14 and 15 (utime, stime); `fields` starts at field 3.
    Ok((tick(11)? + tick(12)?) / 100.0)
}

/// Peak resident memory of this process so far (VmHWM), bytes.
pub(super) fn peak_rss() -> anyhow::Result<u64> {
    let text = std::fs::read_to_string("/proc/self/status")
        .map_err(|e| anyhow::anyhow!("/proc/self/status: {e}"))?;
    let line = text
        .lines()
        .find(|l| l.starts_with("VmHWM:"))
        .ok_or_else(|| anyhow::anyhow!("/proc/self/status has no VmHWM"))?;
    let kb: u64 = line
        .split_whitespace()
        .nth(1)
        .and_then(|v| v.parse().ok())
        .ok_or_else(|| anyhow::anyhow!("cannot read '{line}'"))?;
    Ok(kb * 1024)
}

/// Prints a benchmark's report and, with `out`, writes it there too.
pub fn publish(report: &str, out: Option<&std::path::Path>) -> anyhow::Result<()> {
    print!("{report}");
    write_report(report, out)
}

/// Writes a benchmark's report to `out`, if given.
pub fn write_report(report: &str, out: Option<&std::path::Path>) -> anyhow::Result<()> {
    if let Some(path) = out {
        crate::io::write_user_path(path, report.as_bytes())
            .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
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
