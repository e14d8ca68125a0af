//! Running on a cluster and off a terminal: job lists and the Slurm
//! scripts, plain progress lines, and a signalled task that checkpoints,
//! requeues and resumes exactly.

mod common;

use common::experiment::*;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

#[test]
fn list_job_and_slurm() {
    let d = temp("list");
    let file = d.join("tiny.yaml");
    std::fs::write(&file, tiny(&d.join("results"), 1024, 512)).unwrap();
    let out = gaitlab()
        .arg("experiment")
        .arg(&file)
        .arg("--list")
        .output()
        .unwrap();
    assert_eq!(
        String::from_utf8_lossy(&out.stdout),
        "0\teeppo/seed3\n1\tsac/seed3\n2\teeppo_reuse/seed3\n"
    );
    let out = gaitlab()
        .arg("experiment")
        .arg(&file)
        .args(["--emit", "slurm"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let script = std::fs::read_to_string(d.join("results/tiny/tiny.slurm")).unwrap();
    assert!(
        script.contains("#SBATCH --array=0-2")
            && script.contains("--job \"$SLURM_ARRAY_TASK_ID\"")
            && script.contains("./target/release/gaitlab")
            && !script.contains("cargo run")
    );
    // Per-task logs (their directory made at emit time), a pre-timeout
    // signal, memory and time planned from the estimate and the measured
    // rates, and the tables after every task.
    let results = d.join("results/tiny");
    let r = results.display();
    for line in [
        format!("#SBATCH --output={r}/slurm/%A_%a.out"),
        format!("#SBATCH --error={r}/slurm/%A_%a.err"),
        "#SBATCH --signal=B:USR1@".to_string(),
        // A requeued task appends to its logs (Slurm truncates by default).
        "#SBATCH --open-mode=append".to_string(),
        "#SBATCH --mem=".to_string(),
        "#SBATCH --time=".to_string(),
        "scontrol requeue".to_string(),
        format!("sbatch --dependency=afterok:$jid {r}/tiny.tables.slurm"),
    ] {
        assert!(script.contains(&line), "no {line} in {script}");
    }
    assert!(results.join("slurm").is_dir());
    let tables = std::fs::read_to_string(results.join("tiny.tables.slurm")).unwrap();
    assert!(tables.contains(&format!("tables {r}")) && tables.contains(&format!("report {r}")));
    // An array task as Slurm runs it: the script under bash with its task id.
    let task = Command::new("bash")
        .arg(d.join("results/tiny/tiny.slurm"))
        .env("SLURM_ARRAY_TASK_ID", "1")
        .env("GAITLAB", env!("CARGO_BIN_EXE_gaitlab"))
        .output()
        .unwrap();
    assert!(
        task.status.success(),
        "{}",
        String::from_utf8_lossy(&task.stderr)
    );
    assert!(d.join("results/tiny/sac/seed3/final.json").is_file());
    let out = gaitlab()
        .arg("experiment")
        .arg(&file)
        .args(["--job", "ppo/seed9"])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&out.stderr).contains("no job 'ppo/seed9'"));
    // One job by index, then tables merge whatever exists.
    assert!(gaitlab()
        .arg("experiment")
        .arg(&file)
        .args(["--job", "1"])
        .output()
        .unwrap()
        .status
        .success());
    assert!(d.join("results/tiny/sac/seed3/final.json").is_file());
    assert!(!d.join("results/tiny/eeppo/seed3/final.json").exists());
    let out = gaitlab()
        .arg("tables")
        .arg(d.join("results/tiny"))
        .output()
        .unwrap();
    assert!(out.status.success());
    let comparison = std::fs::read_to_string(d.join("results/tiny/tables/comparison.md")).unwrap();
    assert!(comparison.contains("| sac | 1 |") && !comparison.contains("| eeppo |"));
    let _ = std::fs::remove_dir_all(&d);
}

/// Off a terminal (here stderr is a pipe) a run prints plain progress
/// lines, not nothing until the end: each job's first update, then one
/// every 30 s, and its end with the held-out success.
#[test]
fn off_a_terminal_progress_is_printed_as_plain_lines() {
    let d = temp("plain");
    let file = d.join("tiny.yaml");
    let text =
        tiny(&d.join("results"), 1024, 4096).replace("[eeppo, sac, eeppo_reuse]", "[eeppo, sac]");
    std::fs::write(&file, text).unwrap();
    let out = gaitlab().arg("experiment").arg(&file).output().unwrap();
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    for job in ["eeppo/seed3", "sac/seed3"] {
        let lines: Vec<&str> = err
            .lines()
            .filter(|l| l.starts_with(&format!("{job}: ")))
            .collect();
        assert!(
            lines
                .iter()
                .any(|l| l.contains("/1024 learner steps,") && l.contains("steps/s, ETA")),
            "{job}: {err}"
        );
        assert!(
            lines.last().is_some_and(|l| l.contains("done: held-out success")
                && l.contains("trot success")),
            "{job}: {err}"
        );
    }
    // The ES's steps are shown for the job that has an ES only.
    assert!(err
        .lines()
        .any(|l| l.starts_with("eeppo/seed3: ") && l.contains("ES steps")));
    assert!(
        !err.lines()
            .any(|l| l.starts_with("sac/seed3: ") && l.contains("ES steps")),
        "{err}"
    );
    // The metrics went to each job's event file as they happened, and
    // TensorBoard's own reader reads what gaitlab's decoder reads.
    for (job, learner_tags) in [
        (
            "eeppo/seed3",
            &[
                "ppo/approx_kl",
                "ppo/clip_fraction",
                "ppo/entropy",
                "ppo/policy_std",
            ][..],
        ),
        (
            "sac/seed3",
            &["sac/critic_loss", "sac/actor_loss", "sac/alpha"][..],
        ),
    ] {
        let dir = d.join("results/tiny").join(job);
        let ours = gaitlab::experiment::events::decode(
            &std::fs::read(dir.join(gaitlab::experiment::events::EVENTS)).unwrap(),
        )
        .unwrap();
        let out = Command::new("python3")
            .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/tensorboard/read.py"))
            .arg(&dir)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let theirs: std::collections::BTreeMap<String, Vec<(i64, f32)>> =
            serde_json::from_slice(&out.stdout).unwrap();
        let mut expected: std::collections::BTreeMap<String, Vec<(i64, f32)>> = Default::default();
        for e in &ours {
            for (tag, v) in &e.values {
                expected.entry(tag.clone()).or_default().push((e.step, *v));
            }
        }
        assert_eq!(theirs, expected, "{job}");
        for tag in learner_tags.iter().chain(&[
            "train/episode_return",
            "time/steps_per_second",
            "eval/held_out_success",
        ]) {
            assert!(
                theirs.get(*tag).is_some_and(|v| !v.is_empty()),
                "{job}: no {tag} in {theirs:?}"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_task_signalled_before_its_time_limit_checkpoints_requeues_and_resumes_exactly() {
    // The Slurm script as an array task runs it (bash, its task id, a
    // stand-in `scontrol` that records what it is asked), Slurm's
    // pre-timeout SIGUSR1 sent to the batch shell.
    let d = temp("preempt");
    let text = tiny(&d.join("results"), 4096, 512).replace("[eeppo, sac, eeppo_reuse]", "[eeppo]");
    let file = d.join("tiny.yaml");
    std::fs::write(&file, &text).unwrap();
    let straight = d.join("straight.yaml");
    std::fs::write(&straight, text.replace("name: tiny", "name: straight")).unwrap();
    // On one thread, as the task runs (the provenance names the threads).
    let out = gaitlab()
        .arg("experiment")
        .arg(&straight)
        .args(["--threads", "1"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(gaitlab()
        .arg("experiment")
        .arg(&file)
        .args(["--emit", "slurm"])
        .output()
        .unwrap()
        .status
        .success());
    let bin = d.join("bin");
    std::fs::create_dir_all(&bin).unwrap();
    let record = d.join("scontrol.log");
    std::fs::write(
        bin.join("scontrol"),
        format!("#!/bin/sh\necho \"$@\" >> {}\n", record.display()),
    )
    .unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(bin.join("scontrol"), std::fs::Permissions::from_mode(0o755)).unwrap();
    let task = || {
        Command::new("bash")
            .arg(d.join("results/tiny/tiny.slurm"))
            .env("SLURM_ARRAY_TASK_ID", "0")
            .env("SLURM_JOB_ID", "4242")
            .env("GAITLAB", env!("CARGO_BIN_EXE_gaitlab"))
            .env(
                "PATH",
                format!("{}:{}", bin.display(), std::env::var("PATH").unwrap()),
            )
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    let job = d.join("results/tiny/eeppo/seed3");
    let child = task();
    let start = Instant::now();
    while !job.join("train.csv").exists() && !job.join(".lock").exists() {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "the job never started"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    let signalled = Command::new("kill")
        .args(["-USR1", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(signalled.success());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("stopped at a checkpoint"), "{err}");
    assert_eq!(std::fs::read_to_string(&record).unwrap(), "requeue 4242\n");
    assert!(job.join("checkpoint/state.json").is_file(), "a checkpoint");
    assert!(!job.join("final.json").exists(), "stopped before the end");
    // The requeued task resumes and finishes with the numbers of the run
    // never stopped.
    let out = task().wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for f in COMPARED {
        let a = std::fs::read_to_string(d.join("results/straight/eeppo/seed3").join(f)).unwrap();
        let b = std::fs::read_to_string(job.join(f)).unwrap();
        assert_eq!(a, b, "{f} after the signal, the requeue and the resume");
    }
    let _ = std::fs::remove_dir_all(&d);
}
