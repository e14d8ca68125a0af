//! The experiment tests' fixtures: the binary, a scratch directory, a tiny
//! experiment and a run of it, and the files compared between runs.

use std::path::{Path, PathBuf};
use std::process::Command;

pub fn gaitlab() -> Command {
    Command::new(env!("CARGO_BIN_EXE_gaitlab"))
}

pub fn temp(tag: &str) -> PathBuf {
    super::scratch("exp", tag)
}

/// A tiny experiment: EEPPO (with an ES phase), SAC and EEPPO reusing the
/// ES's episodes, one seed.
pub fn tiny(results: &Path, total_steps: u64, checkpoint_every: u64) -> String {
    format!(
        "name: tiny\nresults: {}\nalgorithms: [eeppo, sac, eeppo_reuse]\nseeds: [3]\ntotal_steps: {total_steps}\nnum_envs: 2\nparallel_jobs: 2\n\
         eval_every: 512\ncheckpoint_every: {checkpoint_every}\nenv:\n  episode_steps: 100\nppo:\n  hidden: [32, 32]\n  num_steps: 64\n  minibatch_size: 64\n  update_epochs: 2\n\
         sac:\n  hidden: [32, 32]\n  learning_starts: 200\n  batch_size: 64\n  buffer_size: 5000\n  updates_per_step: 0.5\n\
         es:\n  population: 3\n  episode_steps: 50\nes_schedule:\n  every_steps: 512\n  iterations: 1\n\
         evaluation:\n  episodes: 3\n",
        results.display()
    )
}

pub fn run(file: &Path) {
    run_with(file, &[]);
}

/// `gaitlab experiment FILE ARGS...`, which must succeed.
pub fn run_with(file: &Path, args: &[&str]) {
    let out = gaitlab()
        .arg("experiment")
        .arg(file)
        .args(args)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    // The error is the last lines (the progress bars come before it).
    let tail: Vec<&str> = err.lines().rev().take(20).collect();
    assert!(
        out.status.success(),
        "gaitlab experiment failed: {}\n{}",
        String::from_utf8_lossy(&out.stdout),
        tail.into_iter().rev().collect::<Vec<_>>().join("\n")
    );
}

pub const COMPARED: [&str; 6] = [
    "eval.csv",
    "eval_episodes.csv",
    "train.csv",
    "final.json",
    "final_episodes.csv",
    "final_trajectory.csv",
];

/// Waits (at most 2 minutes) until a running job has written `ckpt`.
pub fn wait_for_checkpoint(ckpt: &Path) {
    let start = std::time::Instant::now();
    while !ckpt.exists() {
        assert!(
            start.elapsed() < std::time::Duration::from_secs(120),
            "no checkpoint appeared at {}",
            ckpt.display()
        );
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
}

/// A compared file's numbers: final.json without `provenance.threads` (which
/// names how the job ran), any other file as it is.
pub fn numbers(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    match serde_json::from_str::<serde_json::Value>(&text) {
        Ok(mut v) if path.ends_with("final.json") => {
            let threads = v["provenance"]["threads"].take();
            assert!(
                threads.is_u64(),
                "{}: no provenance.threads",
                path.display()
            );
            v.to_string()
        }
        _ => text,
    }
}

/// Every compared file of `jobs` holds the same numbers in two runs.
pub fn same_numbers(a: &Path, b: &Path, jobs: &[&str], what: &str) {
    for job in jobs {
        for f in COMPARED {
            assert_eq!(
                numbers(&a.join(job).join(f)),
                numbers(&b.join(job).join(f)),
                "{job}/{f}: {what}"
            );
        }
    }
}
