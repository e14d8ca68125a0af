//! The experiment runner end to end through the CLI: every output file, a
//! run killed with SIGKILL and restarted equals an uninterrupted one, tables
//! regenerate identically, bad experiment files give clear errors.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn gaitlab() -> Command {
    Command::new(env!("CARGO_BIN_EXE_gaitlab"))
}

fn temp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("gaitlab-exp-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A tiny experiment: EEPPO (with an ES phase), SAC and EEPPO reusing the
/// ES's episodes, one seed.
fn tiny(results: &Path, total_steps: u64, checkpoint_every: u64) -> String {
    format!(
        "name: tiny\nresults: {}\nalgorithms: [eeppo, sac, eeppo_reuse]\nseeds: [3]\ntotal_steps: {total_steps}\nnum_envs: 2\nparallel_jobs: 2\n\
         eval_every: 512\ncheckpoint_every: {checkpoint_every}\nenv:\n  episode_steps: 100\nppo:\n  hidden: [32, 32]\n  num_steps: 64\n  minibatch_size: 64\n  update_epochs: 2\n\
         sac:\n  hidden: [32, 32]\n  learning_starts: 200\n  batch_size: 64\n  buffer_size: 5000\n  updates_per_step: 0.5\n\
         es:\n  population: 3\n  episode_steps: 50\nes_schedule:\n  every_steps: 512\n  iterations: 1\n\
         evaluation:\n  episodes: 3\n",
        results.display()
    )
}

fn run(file: &Path) {
    let out = gaitlab().arg("experiment").arg(file).output().unwrap();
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

const COMPARED: [&str; 6] = [
    "eval.csv",
    "eval_episodes.csv",
    "train.csv",
    "final.json",
    "final_episodes.csv",
    "final_trajectory.csv",
];

#[test]
fn a_tiny_experiment_writes_every_output() {
    let d = temp("full");
    let file = d.join("tiny.yaml");
    // SAC on a budget of its own (the sweep's SAC arms stop earlier).
    let text = tiny(&d.join("results"), 1024, 512).replace(
        "total_steps: 1024",
        "total_steps: 1024\nbudgets:\n  sac: 768",
    );
    std::fs::write(&file, text).unwrap();
    run(&file);
    let exp = d.join("results/tiny");
    // Provenance: the commit the binary was built from, in --version, in
    // the experiment file's header and in every final record.
    let commit = env!("GAITLAB_COMMIT");
    let version = gaitlab().arg("--version").output().unwrap();
    assert!(String::from_utf8_lossy(&version.stdout).contains(commit));
    let settings = std::fs::read_to_string(exp.join("experiment.yaml")).unwrap();
    let header = settings.lines().next().unwrap();
    assert!(
        header.starts_with("# gaitlab ") && header.contains(commit) && header.contains("threads"),
        "{header}"
    );
    for job in ["eeppo/seed3", "sac/seed3"] {
        let record: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(exp.join(job).join("final.json")).unwrap(),
        )
        .unwrap();
        let p = &record["provenance"];
        assert_eq!(p["commit"], commit, "{job}: {p}");
        assert!(
            p["binary_fnv1a64"].as_str().is_some_and(|h| h.len() == 16),
            "{p}"
        );
        assert!(p["threads"].as_u64().is_some_and(|t| t >= 1), "{p}");
    }
    for job in ["eeppo/seed3", "sac/seed3", "eeppo_reuse/seed3"] {
        for f in COMPARED.iter().chain(&["timing.csv"]) {
            assert!(exp.join(job).join(f).is_file(), "{job}/{f}");
        }
        assert!(exp
            .join(job)
            .join("final_policy/weights.safetensors")
            .is_file());
        assert!(
            !exp.join(job).join("checkpoint").exists(),
            "checkpoint removed once the job is done"
        );
    }
    assert!(exp.join("eeppo/seed3/ftg.yaml").is_file());
    for f in [
        "tables/table1.md",
        "tables/table1.csv",
        "tables/comparison.md",
        "tables/comparison.csv",
        "tables/heldout.md",
        "tables/heldout.csv",
        "tables/steadiness.md",
        "tables/steadiness.csv",
        "tables/compute.md",
        "tables/compute.csv",
    ] {
        assert!(exp.join(f).is_file(), "{f}");
    }
    for fig in [
        "fig3_reward",
        "fig4_x_displacement",
        "fig6_roll_pitch",
        "fig7_rates",
        "fig8_foot_trajectories",
        "held_out_success",
    ] {
        assert!(
            exp.join("figures").join(format!("{fig}.svg")).is_file()
                && exp.join("figures").join(format!("{fig}.png")).is_file(),
            "{fig}"
        );
    }
    for alg in ["eeppo", "sac"] {
        assert!(exp.join(format!("figures/fig5_{alg}/walk.gif")).is_file());
        assert!(exp
            .join(format!("figures/fig5_{alg}/snapshots.png"))
            .is_file());
    }
    // The per-term log: each held-out episode's terms add up to its return
    // (reward.scale 1).
    let terms = std::fs::read_to_string(exp.join("eeppo/seed3/final_terms.csv")).unwrap();
    let episodes = std::fs::read_to_string(exp.join("eeppo/seed3/final_episodes.csv")).unwrap();
    assert!(terms
        .starts_with("start,velocity,feet,posture,collision,lost_contact,energy,termination\n"));
    assert_eq!(terms.lines().count(), episodes.lines().count());
    for (t, e) in terms.lines().zip(episodes.lines()).skip(1) {
        let sum: f64 = t
            .split(',')
            .skip(1)
            .map(|v| v.parse::<f64>().unwrap())
            .sum();
        let ret: f64 = e.split(',').nth(1).unwrap().parse().unwrap();
        assert!((sum - ret).abs() < 1e-5, "terms {t} against episode {e}");
    }
    let eval = std::fs::read_to_string(exp.join("eeppo/seed3/eval.csv")).unwrap();
    assert_eq!(eval.lines().count(), 3, "evaluations at 512 and 1024 steps");
    assert!(eval.starts_with(
        "learner_steps,es_steps,total_env_steps,held_out_episodes,held_out_success_rate"
    ));
    // Every periodic evaluation's held-out episodes, one row each.
    let per_episode = std::fs::read_to_string(exp.join("eeppo/seed3/eval_episodes.csv")).unwrap();
    assert_eq!(per_episode.lines().count(), 1 + 2 * 3, "{per_episode}");
    assert!(per_episode.starts_with("learner_steps,start,return,length,end,success"));
    // Training episodes count their end reasons too.
    let train = std::fs::read_to_string(exp.join("eeppo/seed3/train.csv")).unwrap();
    assert!(train.lines().next().unwrap().ends_with(
        "falls,ends_tilt,ends_base_too_low,ends_foot_above_base,ends_heading,ends_stuck,ends_time_limit"
    ));
    let comparison = std::fs::read_to_string(exp.join("tables/comparison.md")).unwrap();
    assert!(
        comparison.contains("| eeppo | 1 |") && comparison.contains("| sac | 1 |"),
        "{comparison}"
    );
    let heldout = std::fs::read_to_string(exp.join("tables/heldout.md")).unwrap();
    assert!(
        heldout.contains("| eeppo | 1 | 3 |") && heldout.contains("| eeppo | sac |"),
        "{heldout}"
    );

    // The held-out evaluation: 3 starts, each with its end reason; and
    // `gaitlab evaluate` on the stored policy reproduces it, and tests it on
    // other starts.
    // eeppo_reuse's ES episodes reached PPO; EEPPO's did not.
    let reused = |alg: &str| -> u64 {
        let v: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(exp.join(alg).join("seed3/final.json")).unwrap(),
        )
        .unwrap();
        v["es_steps_reused"].as_u64().unwrap()
    };
    assert!(reused("eeppo_reuse") > 0);
    assert_eq!(reused("eeppo"), 0);
    let episodes = std::fs::read_to_string(exp.join("eeppo/seed3/final_episodes.csv")).unwrap();
    assert_eq!(episodes.lines().count(), 4, "{episodes}");
    let ends = [
        "tilt",
        "base_too_low",
        "foot_above_base",
        "heading",
        "stuck",
        "time_limit",
    ];
    for line in episodes.lines().skip(1) {
        let end = line.split(',').nth(3).unwrap();
        assert!(ends.contains(&end), "end reason {end}");
    }
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(exp.join("eeppo/seed3/final.json")).unwrap())
            .unwrap();
    let evaluate = |args: &[&str]| -> serde_json::Value {
        let out = gaitlab()
            .arg("evaluate")
            .arg(exp.join("eeppo/seed3"))
            .args(args)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let again = evaluate(&["--out", d.join("ev_default").to_str().unwrap()]);
    assert_eq!(
        again, record["held_out"],
        "the stored held-out evaluation reproduces"
    );
    // SAC's compact final policy (no buffer, no critics) too.
    let sac_record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(exp.join("sac/seed3/final.json")).unwrap())
            .unwrap();
    assert_eq!(sac_record["learner_steps"], 768, "SAC's own budget");
    assert_eq!(record["learner_steps"], 1024);
    let out = gaitlab()
        .arg("evaluate")
        .arg(exp.join("sac/seed3"))
        .args(["--out", d.join("ev_sac").to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let sac_again: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(sac_again, sac_record["held_out"]);
    let other = evaluate(&[
        "--starts",
        "2",
        "--seed",
        "9",
        "--out",
        d.join("ev9").to_str().unwrap(),
    ]);
    assert_eq!(other["episodes"], 2);
    assert_eq!(other["seed"], 9);
    for key in [
        "success_rate",
        "mean_length",
        "mean_return",
        "mean_speed",
        "end_reasons",
    ] {
        assert!(!other[key].is_null(), "{key}");
    }
    assert_eq!(
        std::fs::read_to_string(d.join("ev9/episodes.csv"))
            .unwrap()
            .lines()
            .count(),
        3
    );
    assert_ne!(
        other["mean_return"], again["mean_return"],
        "other starts, other episodes"
    );

    // Rerunning does not redo finished work (final.json untouched).
    let before = std::fs::metadata(exp.join("eeppo/seed3/final.json"))
        .unwrap()
        .modified()
        .unwrap();
    run(&file);
    assert_eq!(
        std::fs::metadata(exp.join("eeppo/seed3/final.json"))
            .unwrap()
            .modified()
            .unwrap(),
        before
    );

    // Tables regenerate identically from the stored results.
    let snapshot = |p: &Path| -> Vec<(String, Vec<u8>)> {
        let mut v: Vec<_> = std::fs::read_dir(p)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.is_file())
            .map(|p| (p.display().to_string(), std::fs::read(&p).unwrap()))
            .collect();
        v.sort();
        v
    };
    let (t0, f0) = (
        snapshot(&exp.join("tables")),
        snapshot(&exp.join("figures")),
    );
    assert!(gaitlab()
        .arg("tables")
        .arg(&exp)
        .output()
        .unwrap()
        .status
        .success());
    assert_eq!(snapshot(&exp.join("tables")), t0);
    assert_eq!(snapshot(&exp.join("figures")), f0);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_killed_run_resumes_to_the_same_results() {
    let d = temp("kill");
    let (steps, every) = (4096, 512);
    let straight = d.join("straight.yaml");
    std::fs::write(&straight, tiny(&d.join("a"), steps, every)).unwrap();
    run(&straight);
    let killed = d.join("killed.yaml");
    std::fs::write(&killed, tiny(&d.join("b"), steps, every)).unwrap();
    let mut child = gaitlab()
        .arg("experiment")
        .arg(&killed)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let ckpt = d.join("b/tiny/eeppo/seed3/checkpoint/state.json");
    let start = Instant::now();
    while !ckpt.exists() {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no checkpoint appeared"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    // A second process on the same job waits for it, naming the first.
    let mut second = gaitlab()
        .arg("experiment")
        .arg(&killed)
        .args(["--job", "eeppo/seed3"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    let stderr = second.stderr.take().unwrap();
    std::thread::spawn(move || {
        use std::io::BufRead;
        for line in std::io::BufReader::new(stderr)
            .lines()
            .map_while(Result::ok)
        {
            let _ = tx.send(line);
        }
    });
    let holder = format!("pid {}", child.id());
    let waiting = loop {
        match rx.recv_timeout(Duration::from_secs(60)) {
            Ok(line) if line.contains("waiting: another process runs it") => break line,
            Ok(_) => {}
            Err(e) => panic!("the second process never said it waits: {e}"),
        }
    };
    assert!(waiting.contains(&holder), "{waiting}");
    second.kill().unwrap();
    second.wait().unwrap();
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    assert!(
        !d.join("b/tiny/eeppo/seed3/final.json").exists(),
        "killed before the job finished"
    );
    // As if the kill had come between a checkpoint's two renames: no
    // `checkpoint/`, a complete `.checkpoint.tmpPID` beside it; and a
    // killed writer's temporary file.
    let job = d.join("b/tiny/eeppo/seed3");
    // (If the kill itself came inside a replace, `checkpoint/` is already
    // missing and the run's own temporary is the one to recover.)
    let moved = job.join("checkpoint").exists();
    if moved {
        std::fs::rename(job.join("checkpoint"), job.join(".checkpoint.tmp999999")).unwrap();
    }
    std::fs::write(job.join(".train.csv.tmp999999"), "half a file").unwrap();
    let out = gaitlab().arg("experiment").arg(&killed).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains("recovered from") && (!moved || err.contains(".checkpoint.tmp999999")),
        "the checkpoint is recovered, not the job restarted: {err}"
    );
    assert!(
        !job.join(".train.csv.tmp999999").exists(),
        "stale temporary removed"
    );
    for job in ["eeppo/seed3", "sac/seed3", "eeppo_reuse/seed3"] {
        for f in COMPARED {
            let a = std::fs::read_to_string(d.join("a/tiny").join(job).join(f)).unwrap();
            let b = std::fs::read_to_string(d.join("b/tiny").join(job).join(f)).unwrap();
            assert_eq!(a, b, "{job}/{f} after kill and resume");
        }
        // The live metrics too: what the killed run appended after its last
        // checkpoint was cut back and written again, the same (all but the
        // wall clock's steps per second).
        let events = |run: &str| -> Vec<(i64, Vec<(String, f32)>)> {
            let path = d
                .join(run)
                .join("tiny")
                .join(job)
                .join(gaitlab::experiment::events::EVENTS);
            gaitlab::experiment::events::decode(&std::fs::read(path).unwrap())
                .unwrap()
                .into_iter()
                .map(|e| {
                    let kept = e
                        .values
                        .into_iter()
                        .filter(|(t, _)| t != "time/steps_per_second");
                    (e.step, kept.collect())
                })
                .collect()
        };
        let (a, b) = (events("a"), events("b"));
        assert!(a.len() > 4, "{job}: {} events", a.len());
        assert_eq!(a, b, "{job}: the event file after kill and resume");
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn bad_experiment_files_name_the_key_and_file() {
    let d = temp("bad");
    let cases = [
        (
            "unknown.yaml",
            tiny(&d, 1024, 512).replace("num_envs: 2", "num_envs: 2\nnum_env: 3"),
            "num_env",
        ),
        (
            "nested.yaml",
            tiny(&d, 1024, 512).replace("  update_epochs: 2", "  update_epoch: 2"),
            "update_epoch",
        ),
        (
            "value.yaml",
            tiny(&d, 1024, 512).replace("total_steps: 1024", "total_steps: lots"),
            "total_steps",
        ),
        (
            "alg.yaml",
            tiny(&d, 1024, 512).replace("[eeppo, sac, eeppo_reuse]", "[eeppo, dqn]"),
            "dqn",
        ),
        (
            "zero.yaml",
            tiny(&d, 1024, 512).replace("eval_every: 512", "eval_every: 0"),
            "eval_every",
        ),
        (
            "malformed.yaml",
            "name: [unclosed".to_string(),
            "malformed.yaml",
        ),
        // Values that used to panic or hang, refused before any work.
        (
            "steps0.yaml",
            tiny(&d, 1024, 512).replace("  num_steps: 64", "  num_steps: 0"),
            "ppo.num_steps",
        ),
        (
            "buffer0.yaml",
            tiny(&d, 1024, 512).replace("  buffer_size: 5000", "  buffer_size: 0"),
            "sac.buffer_size",
        ),
        (
            "updates.yaml",
            tiny(&d, 1024, 512).replace("  updates_per_step: 0.5", "  updates_per_step: 1e30"),
            "sac.updates_per_step",
        ),
        // A misspelt learner section: the settings and the sections listed.
        (
            "learner_typo.yaml",
            tiny(&d, 1024, 512).replace("\nppo:\n", "\nppoo:\n"),
            "unknown field `ppoo`",
        ),
        (
            "learner_typo_sections.yaml",
            tiny(&d, 1024, 512).replace("\nppo:\n", "\nppoo:\n"),
            "or a learner's section: ppo, sac",
        ),
        // A learner's own budget, once silently overridden by total_steps.
        (
            "ppo_budget.yaml",
            tiny(&d, 1024, 512).replace(
                "  update_epochs: 2",
                "  update_epochs: 2\n  total_steps: 5000",
            ),
            "ppo.total_steps: a job's budget is the file's total_steps",
        ),
        (
            "sac_budget.yaml",
            tiny(&d, 1024, 512).replace(
                "  buffer_size: 5000",
                "  buffer_size: 5000\n  total_steps: 5000",
            ),
            "sac.total_steps",
        ),
        (
            "twice.yaml",
            tiny(&d, 1024, 512).replace("seeds: [3]", "seeds: [3, 3]"),
            "listed twice",
        ),
        (
            "budget.yaml",
            tiny(&d, 1024, 512)
                .replace("total_steps: 1024", "total_steps: 1024\nbudgets:\n  ppo: 5"),
            "budgets.ppo",
        ),
        (
            "escape.yaml",
            tiny(&d, 1024, 512).replace("name: tiny", "name: .."),
            "plain directory name",
        ),
        // More memory than any machine has: refused before a world is built.
        (
            "memory.yaml",
            tiny(&d, 1024, 512).replace("  buffer_size: 5000", "  buffer_size: 100000000000"),
            "sac.buffer_size",
        ),
        // Nesting that makes the parser's time grow as its square.
        (
            "brackets.yaml",
            format!("name: {}{}", "[".repeat(200_000), "]".repeat(200_000)),
            "nested more than",
        ),
    ];
    for (name, text, needle) in cases {
        let p = d.join(name);
        std::fs::write(&p, text).unwrap();
        let out = gaitlab().arg("experiment").arg(&p).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{name} accepted");
        assert!(err.contains(name) && err.contains(needle), "{name}: {err}");
    }
    let out = gaitlab()
        .args(["experiment", "/nonexistent/x.yaml"])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent/x.yaml"));
    for command in ["render", "evaluate", "report"] {
        let out = gaitlab()
            .args([command, "/nonexistent/job"])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && err.contains("/nonexistent/job") && !err.contains("../.."),
            "{command}: {err}"
        );
    }
    let _ = std::fs::remove_dir_all(&d);
}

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

#[test]
fn another_robot_trains_from_its_spec_alone() {
    // The Aliengo named in env.sim; the FTG's nominal feet and the base COM
    // left out of the file come from its spec and URDF.
    let d = temp("aliengo");
    let file = d.join("tiny.yaml");
    let text = tiny(&d.join("results"), 512, 512)
        .replace("[eeppo, sac, eeppo_reuse]", "[ppo_fixed_ftg]")
        .replace(
            "env:\n  episode_steps: 100\n",
            "env:\n  episode_steps: 100\n  sim: {profile: metagym, robot: assets/aliengo/robot.yaml}\n",
        );
    std::fs::write(&file, &text).unwrap();
    run(&file);
    let resolved: serde_yaml_ng::Value = serde_yaml_ng::from_str(
        &std::fs::read_to_string(d.join("results/tiny/experiment.yaml")).unwrap(),
    )
    .unwrap();
    let sim = &resolved["env"]["sim"];
    assert_eq!(sim["urdf"].as_str(), Some("assets/aliengo/aliengo.urdf"));
    assert_eq!(sim["base_height"].as_f64(), Some(0.35));
    assert_eq!(sim["motor"]["torque_limit"].as_f64(), Some(44.4));
    let spec: serde_yaml_ng::Value =
        serde_yaml_ng::from_str(&std::fs::read_to_string("assets/aliengo/robot.yaml").unwrap())
            .unwrap();
    assert_eq!(resolved["ftg"]["nominal_feet"], spec["nominal_feet"]);
    let com: Vec<f64> = resolved["ftg"]["com_offset"]
        .as_sequence()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(
        com,
        [0.008465, 0.004045, -0.000763],
        "the Aliengo trunk's COM"
    );
    let job = d.join("results/tiny/ppo_fixed_ftg/seed3");
    assert!(job.join("final.json").is_file() && job.join("final_terms.csv").is_file());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn runs_from_any_directory() {
    // The bundled A1 is found outside the project directory; a URDF that is
    // neither on disk nor bundled is still an error naming it.
    let d = temp("elsewhere");
    let stand = |extra: &[&str]| {
        let out = gaitlab()
            .current_dir(&d)
            .args(["sim", "--scenario", "stand"])
            .args(extra)
            .output()
            .unwrap();
        (out.status.success(), out)
    };
    let (ok, out) = stand(&["--steps", "5", "--out", "s.csv"]);
    assert!(ok, "{}", String::from_utf8_lossy(&out.stderr));
    let csv = std::fs::read_to_string(d.join("s.csv")).unwrap();
    assert_eq!(csv.lines().count(), 6);
    let (ok, out) = stand(&["--steps", "5", "--urdf", "assets/b2/b2.urdf"]);
    assert!(!ok);
    assert!(String::from_utf8_lossy(&out.stderr).contains("assets/b2/b2.urdf"));
    // The bundled Aliengo too, by its spec; a spec that is neither on disk
    // nor bundled is an error naming the settings file and the spec.
    std::fs::write(
        d.join("aliengo.yaml"),
        "profile: metagym\nrobot: assets/aliengo/robot.yaml\n",
    )
    .unwrap();
    let (ok, out) = stand(&[
        "--steps",
        "5",
        "--settings",
        "aliengo.yaml",
        "--out",
        "a.csv",
    ]);
    assert!(ok, "{}", String::from_utf8_lossy(&out.stderr));
    let aliengo = std::fs::read_to_string(d.join("a.csv")).unwrap();
    assert_ne!(aliengo, csv, "another robot, another standing height");
    std::fs::write(d.join("b2.yaml"), "robot: assets/b2/robot.yaml\n").unwrap();
    let (ok, out) = stand(&["--steps", "5", "--settings", "b2.yaml"]);
    assert!(!ok);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("b2.yaml") && err.contains("assets/b2/robot.yaml"),
        "{err}"
    );
    // The default sensitivity file is bundled: from elsewhere, the error is
    // the run directory's, not a missing experiments/sensitivity.yaml.
    let out = gaitlab()
        .current_dir(&d)
        .args(["sensitivity", "no_such_run"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.contains("no_such_run") && !err.contains("sensitivity file"),
        "{err}"
    );
    // --out to a device is written through (not replaced by a file), and to
    // a symlink writes the file it points to, keeping the link.
    let (ok, out) = stand(&["--steps", "3", "--out", "/dev/stdout"]);
    assert!(ok, "{}", String::from_utf8_lossy(&out.stderr));
    let header = csv.lines().next().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains(header), "the CSV went to stdout: {text}");
    std::fs::write(d.join("real.csv"), "old").unwrap();
    std::os::unix::fs::symlink("real.csv", d.join("link.csv")).unwrap();
    let (ok, out) = stand(&["--steps", "3", "--out", "link.csv"]);
    assert!(ok, "{}", String::from_utf8_lossy(&out.stderr));
    let link = std::fs::symlink_metadata(d.join("link.csv")).unwrap();
    assert!(link.file_type().is_symlink(), "the link is kept");
    let written = std::fs::read_to_string(d.join("real.csv")).unwrap();
    assert_eq!(written.lines().count(), 4, "its file is written");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn tables_name_a_missing_column_instead_of_panicking() {
    let d = temp("columns");
    let job = d.join("broken/ppo/seed0");
    std::fs::create_dir_all(&job).unwrap();
    let e = r#"{"episode_return": 1.0, "length": 10, "fell": true, "distance": 0.1, "speed": 0.3,
        "roll_std": 0, "roll_mean": 0, "roll_max": 0, "roll_min": 0,
        "pitch_std": 0, "pitch_mean": 0, "pitch_max": 0, "pitch_min": 0}"#;
    std::fs::write(
        job.join("final.json"),
        format!(r#"{{"algorithm": "ppo", "seed": 0, "learner_steps": 10, "es_steps": 0, "evaluation": {e}}}"#),
    )
    .unwrap();
    std::fs::write(job.join("eval.csv"), "learner_steps,length\n10,10\n").unwrap();
    std::fs::write(job.join("final_trajectory.csv"), "t,x\n0.0,0.0\n").unwrap();
    let out = gaitlab()
        .arg("tables")
        .arg(d.join("broken"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "an error, not a panic: {err}");
    assert!(
        err.contains("eval.csv") && err.contains("'return'"),
        "{err}"
    );
    // Then the trajectory's first missing column, then a short row.
    let tables = |d: &Path| {
        let out = gaitlab().arg("tables").arg(d).output().unwrap();
        assert_eq!(out.status.code(), Some(1), "an error, not a panic");
        String::from_utf8_lossy(&out.stderr).to_string()
    };
    std::fs::write(job.join("eval.csv"), "learner_steps,return\n10,1.5\n").unwrap();
    let err = tables(&d.join("broken"));
    assert!(
        err.contains("final_trajectory.csv") && err.contains("'roll'"),
        "{err}"
    );
    std::fs::write(job.join("eval.csv"), "learner_steps,return\n10\n").unwrap();
    let err = tables(&d.join("broken"));
    assert!(
        err.contains("eval.csv")
            && err.contains("line 2")
            && err.contains("1 values under 2 columns"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn finished_jobs_are_archived_compactly_and_taken_from_the_archive() {
    let d = temp("archive");
    let file = d.join("tiny.yaml");
    let text = tiny(&d.join("results"), 512, 512)
        .replace("[eeppo, sac, eeppo_reuse]", "[ppo, sac]")
        .replace(
            "name: tiny\n",
            &format!("name: tiny\narchive: {}\n", d.join("archive").display()),
        );
    std::fs::write(&file, &text).unwrap();
    run(&file);
    let archive = d.join("archive");
    assert!(archive.join("experiment.yaml").is_file());
    for job in ["ppo/seed3", "sac/seed3"] {
        for f in COMPARED.iter().chain(&["timing.csv"]) {
            assert_eq!(
                std::fs::read(archive.join(job).join(f)).unwrap(),
                std::fs::read(d.join("results/tiny").join(job).join(f)).unwrap(),
                "{job}/{f}"
            );
        }
        let state: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(archive.join(job).join("final_policy/state.json")).unwrap(),
        )
        .unwrap();
        assert_eq!(state["policy_only"], true, "{job}: the compact policy");
        assert!(!archive.join(job).join("checkpoint").exists());
    }
    // The archive's tables are the results' tables.
    for dir in [archive.clone(), d.join("results/tiny")] {
        assert!(gaitlab()
            .arg("tables")
            .arg(&dir)
            .output()
            .unwrap()
            .status
            .success());
    }
    assert_eq!(
        std::fs::read(archive.join("tables/heldout.md")).unwrap(),
        std::fs::read(d.join("results/tiny/tables/heldout.md")).unwrap()
    );
    // A fresh machine: no results/, the archive committed. The runner takes
    // the finished jobs from there (a marker in the archive's log comes
    // back) instead of running them again.
    std::fs::remove_dir_all(d.join("results")).unwrap();
    let marked = archive.join("ppo/seed3/train.csv");
    let mut log = std::fs::read_to_string(&marked).unwrap();
    log.push_str("# from the archive\n");
    std::fs::write(&marked, &log).unwrap();
    run(&file);
    assert_eq!(
        std::fs::read_to_string(d.join("results/tiny/ppo/seed3/train.csv")).unwrap(),
        log
    );
    assert!(d
        .join("results/tiny/sac/seed3/final_policy/weights.safetensors")
        .is_file());
    let out = gaitlab()
        .arg("evaluate")
        .arg(d.join("results/tiny/sac/seed3"))
        .args(["--out", d.join("ev").to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn same_results_on_one_thread_per_job_and_on_two() {
    let d = temp("threads");
    let mut dirs = Vec::new();
    for threads in ["1", "2"] {
        let file = d.join(format!("t{threads}.yaml"));
        let results = d.join(format!("r{threads}"));
        std::fs::write(
            &file,
            tiny(&results, 1024, 512).replace("[eeppo, sac, eeppo_reuse]", "[eeppo, sac]"),
        )
        .unwrap();
        let out = gaitlab()
            .arg("experiment")
            .arg(&file)
            .args(["--threads", threads])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        dirs.push(results.join("tiny"));
    }
    // The numbers, that is: final.json's provenance names the threads.
    let numbers = |path: &Path| {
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
    };
    for job in ["eeppo/seed3", "sac/seed3"] {
        for f in COMPARED {
            assert_eq!(
                numbers(&dirs[0].join(job).join(f)),
                numbers(&dirs[1].join(job).join(f)),
                "{job}/{f}: 1 thread against 2"
            );
        }
    }
    let out = gaitlab()
        .arg("experiment")
        .arg(d.join("t1.yaml"))
        .args(["--threads", "0"])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&out.stderr).contains("--threads"));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn sensitivity_repeats_the_final_evaluation_and_names_a_bad_variant() {
    let d = temp("sensitivity");
    let file = d.join("tiny.yaml");
    std::fs::write(
        &file,
        tiny(&d.join("results"), 512, 512)
            .replace("[eeppo, sac, eeppo_reuse]", "[ppo_fixed_ftg, sac]"),
    )
    .unwrap();
    run(&file);
    let variants = d.join("variants.yaml");
    std::fs::write(
        &variants,
        "starts: 3\nvariants:\n  - name: trained\n  - name: icy\n    env: {sim: {ground: {lateral_friction: 0.05}}}\n  - name: old_world\n    env: {sim: gaitlab_v1}\ncomparisons:\n  - [ppo_fixed_ftg, sac]\n",
    )
    .unwrap();
    let exp = d.join("results/tiny");
    let sensitivity = || {
        let out = gaitlab()
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .arg("sensitivity")
            .arg(&exp)
            .arg("--file")
            .arg(&variants)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    };
    sensitivity();
    let csv = std::fs::read_to_string(exp.join("sensitivity/sensitivity.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 2 * 3, "{csv}");
    // `trained` is the job's own final held-out evaluation, episode for episode.
    for alg in ["ppo_fixed_ftg", "sac"] {
        let record: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(exp.join(alg).join("seed3/final.json")).unwrap(),
        )
        .unwrap();
        let row: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(
                exp.join(format!("sensitivity/rows/{alg}_seed3_trained.json")),
            )
            .unwrap(),
        )
        .unwrap();
        assert_eq!(row["success_rate"], record["held_out"]["success_rate"]);
        assert_eq!(
            row["trot_success_rate"],
            record["held_out"]["trot_success_rate"]
        );
        assert_eq!(row["mean_speed"], record["held_out"]["mean_speed"]);
        assert_eq!(row["end_reasons"], record["held_out"]["end_reasons"]);
        let icy: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(exp.join(format!("sensitivity/rows/{alg}_seed3_icy.json")))
                .unwrap(),
        )
        .unwrap();
        assert_ne!(
            icy["mean_speed"], row["mean_speed"],
            "{alg}: ice changes the episodes"
        );
    }
    let md = std::fs::read_to_string(exp.join("sensitivity/sensitivity.md")).unwrap();
    assert!(
        md.contains("| icy |") && md.contains("| ppo_fixed_ftg | sac | icy |"),
        "{md}"
    );
    assert!(std::fs::read_to_string(exp.join("sensitivity/gait.md"))
        .unwrap()
        .contains("| sac |"));
    // A record of the format before trot success is recomputed, not read
    // as a record without trots.
    let trained = exp.join("sensitivity/rows/sac_seed3_trained.json");
    let fresh = std::fs::read_to_string(&trained).unwrap();
    let mut old: serde_json::Value = serde_json::from_str(&fresh).unwrap();
    old.as_object_mut().unwrap().remove("trot_success_rate");
    old["gaits"] = serde_json::json!([{"duty": [0.5, 0.5, 0.5, 0.5], "phase": [0.0, 0.5, 0.5, 0.0],
        "frequency": 2.0, "trot": true, "hind_drag": false}]);
    std::fs::write(&trained, old.to_string()).unwrap();
    sensitivity();
    assert_eq!(std::fs::read_to_string(&trained).unwrap(), fresh);
    // A variant that names a key the environment does not have.
    std::fs::write(
        &variants,
        "variants:\n  - name: typo\n    env: {sim: {engine: {gravty: [0, 0, -9]}}}\n",
    )
    .unwrap();
    let out = gaitlab()
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .arg("sensitivity")
        .arg(&exp)
        .arg("--file")
        .arg(&variants)
        .arg("--out")
        .arg(d.join("s2"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("typo") && err.contains("gravty"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn every_committed_experiment_file_is_valid_and_the_smoke_run_writes_its_outputs() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    // experiments/*.yaml and the blocks' folders (experiments/claims/);
    // experiments/sim/ holds world profiles, not experiments.
    let yaml_in = |dir: PathBuf| -> Vec<PathBuf> {
        std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| {
                p.extension().is_some_and(|x| x == "yaml") && !p.ends_with("sensitivity.yaml")
            })
            .collect()
    };
    let mut files = yaml_in(root.join("experiments"));
    files.extend(yaml_in(root.join("experiments/claims")));
    files.sort();
    assert!(files.len() >= 13, "{files:?}");
    for f in &files {
        let out = gaitlab()
            .arg("experiment")
            .arg(f)
            .arg("--list")
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}: {}",
            f.display(),
            String::from_utf8_lossy(&out.stderr)
        );
    }
    // The smoke run, from the project directory as the README runs things.
    let d = temp("smoke");
    let text = std::fs::read_to_string(root.join("experiments/smoke.yaml"))
        .unwrap()
        .replace(
            "name: smoke\n",
            &format!("name: smoke\nresults: {}\n", d.display()),
        );
    let file = d.join("smoke.yaml");
    std::fs::write(&file, text).unwrap();
    let out = gaitlab()
        .current_dir(root)
        .arg("experiment")
        .arg(&file)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for f in [
        "tables/heldout.md",
        "tables/table1.md",
        "figures/held_out_success.png",
        "figures/fig5_eeppo/walk.gif",
        "eeppo/seed0/final_policy/weights.safetensors",
        "sac/seed0/final.json",
    ] {
        assert!(d.join("smoke").join(f).is_file(), "{f}");
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_job_never_resumes_or_reports_under_changed_settings() {
    let d = temp("changed");
    let file = d.join("tiny.yaml");
    let text = tiny(&d.join("results"), 512, 512).replace("[eeppo, sac, eeppo_reuse]", "[ppo]");
    std::fs::write(&file, &text).unwrap();
    run(&file);
    let final_json = d.join("results/tiny/ppo/seed3/final.json");
    let before = std::fs::read_to_string(&final_json).unwrap();
    // What only decides where jobs run may change.
    std::fs::write(&file, text.replace("parallel_jobs: 2", "parallel_jobs: 1")).unwrap();
    run(&file);
    let experiment_yaml = d.join("results/tiny/experiment.yaml");
    let settings = std::fs::read_to_string(&experiment_yaml).unwrap();
    // A setting that decides the numbers may not.
    let changed = text.replace("  update_epochs: 2", "  update_epochs: 3");
    std::fs::write(&file, &changed).unwrap();
    let out = gaitlab().arg("experiment").arg(&file).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "accepted a changed config");
    assert!(
        err.contains("ppo.update_epochs: 2 -> 3") && err.contains("--restart"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_to_string(&final_json).unwrap(),
        before,
        "nothing lost"
    );
    // The refused run left the experiment's settings file as it was (readers
    // of the finished job take its environment from there).
    assert_eq!(
        std::fs::read_to_string(&experiment_yaml).unwrap(),
        settings,
        "a refused run rewrote experiment.yaml"
    );
    // --restart runs it afresh under the new settings.
    let out = gaitlab()
        .arg("experiment")
        .arg(&file)
        .args(["--job", "ppo/seed3", "--restart"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_ne!(std::fs::read_to_string(&final_json).unwrap(), before);
    run(&file);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn the_report_is_one_self_contained_page_with_tables_figures_and_renders() {
    // A committed experiment, copied without its renders: the report makes
    // them (the best seed of each arm) and embeds everything.
    let d = temp("report");
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/results/sweep_paper");
    let exp = d.join("sweep_paper");
    let status = Command::new("cp")
        .arg("-r")
        .arg(&src)
        .arg(&exp)
        .status()
        .unwrap();
    assert!(status.success());
    for e in std::fs::read_dir(exp.join("figures")).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            std::fs::remove_dir_all(p).unwrap();
        }
    }
    let report = || {
        let out = gaitlab().arg("report").arg(&exp).output().unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        std::fs::read_to_string(exp.join("index.html")).unwrap()
    };
    let html = report();
    let images = html.matches("<img ").count();
    let embedded = html.matches("src=\"data:image/").count();
    assert_eq!(images, embedded, "every image embedded");
    assert!(
        !html.contains("src=\"http") && !html.contains("href=\"http"),
        "nothing fetched"
    );
    // Eight figures (rliable's performance profile and interval estimates
    // among them), then a
    // snapshot, a GIF and the footfalls per arm; the page ends with its
    // provenance.
    let arms = ["eeppo", "ppo", "ppo_fixed_ftg"];
    assert_eq!(images, 8 + 3 * arms.len());
    assert!(html.contains("Performance profile"));
    assert!(
        html.contains(&format!("commit {}", env!("GAITLAB_COMMIT"))),
        "the page names the commit"
    );
    let stamp = |arm: &str| -> serde_json::Value {
        serde_json::from_str(
            &std::fs::read_to_string(exp.join(format!("figures/fig5_{arm}/render.json"))).unwrap(),
        )
        .unwrap()
    };
    for arm in arms {
        assert!(exp
            .join(format!("figures/fig5_{arm}/snapshots.png"))
            .is_file());
        // The render is of the seed its caption names.
        let s = stamp(arm);
        assert_eq!(s["algorithm"], arm);
        let caption = format!("{arm} seed {}: ", s["seed"]);
        assert!(html.contains(&caption), "{caption} in the page");
    }
    // A render of another seed left in the directory (as the tables step
    // leaves seed 1's) is redrawn, not captioned with the best seed's name.
    let best = stamp("eeppo");
    let mut other = best.clone();
    other["seed"] = serde_json::json!(best["seed"].as_u64().unwrap() % 10 + 1);
    std::fs::write(
        exp.join("figures/fig5_eeppo/render.json"),
        other.to_string(),
    )
    .unwrap();
    let _ = report();
    assert_eq!(stamp("eeppo"), best);
    assert!(
        html.matches("<table>").count() >= 4,
        "held-out, tests, Table 1, comparison"
    );
    assert!(
        html.contains("data-images=\"pending\""),
        "the page counts its images itself"
    );
    // Results stored before final policies were kept: said, not an error.
    std::fs::remove_dir_all(exp.join("figures/fig5_ppo")).unwrap();
    for e in std::fs::read_dir(exp.join("ppo")).unwrap() {
        let _ = std::fs::remove_dir_all(e.unwrap().path().join("final_policy"));
    }
    assert!(report().contains("no final policy stored"));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn errors_say_by_their_kind_what_failed() {
    use gaitlab::experiment::{ExperimentConfig, ExperimentError};
    use gaitlab::results::tables;
    let d = temp("typed");
    // A setting out of range: the file, and the key in the detail.
    let file = d.join("bad.yaml");
    std::fs::write(
        &file,
        tiny(&d, 1024, 512).replace("eval_every: 512", "eval_every: 0"),
    )
    .unwrap();
    match ExperimentConfig::from_file(&file) {
        Err(ExperimentError::File { what, path, detail }) => {
            assert_eq!((what, path.as_path()), ("experiment file", file.as_path()));
            assert!(detail.contains("eval_every"), "{detail}");
        }
        other => panic!("{other:?}"),
    }
    // A results directory that is not there.
    let missing = d.join("no_results");
    match tables::load(&missing) {
        Err(ExperimentError::File { what, path, .. }) => {
            assert_eq!((what, path), ("results directory", missing));
        }
        Err(other) => panic!("{other:?}"),
        Ok(_) => panic!("results from a directory that is not there"),
    }
    // A checkpoint no learner wrote: the learner layer's own error.
    match gaitlab::results::render::load_policy(&d.join("no_checkpoint"), 1) {
        Err(ExperimentError::Learner(_)) => {}
        Err(other) => panic!("{other:?}"),
        Ok(_) => panic!("loaded a checkpoint that is not there"),
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// Issue 26's protocol: `es_schedule.final_ppo_steps` keeps every ES phase
/// out of a job's last steps (so PPO updates the policy under the final
/// generator before the final evaluation), and `env.training_starts` makes
/// training resets perturbed (the fixed-FTG control); without them the ES
/// runs up to the end, as every earlier block did.
#[test]
fn the_last_es_phase_leaves_ppo_steps_before_the_final_evaluation() {
    let d = temp("final-ppo");
    let es_steps = |extra: &str, name: &str| -> Vec<u64> {
        let file = d.join(format!("{name}.yaml"));
        let text = tiny(&d.join("results"), 2048, 4096)
            .replace("name: tiny", &format!("name: {name}"))
            .replace("[eeppo, sac, eeppo_reuse]", "[eeppo]")
            .replace("  iterations: 1\n", &format!("  iterations: 1\n{extra}"));
        std::fs::write(&file, text).unwrap();
        run(&file);
        let es =
            std::fs::read_to_string(d.join(format!("results/{name}/eeppo/seed3/es.csv"))).unwrap();
        let mut lines = es.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let col = header.iter().position(|h| *h == "learner_steps").unwrap();
        lines
            .map(|l| l.split(',').nth(col).unwrap().parse().unwrap())
            .collect()
    };
    let to_the_end = es_steps("", "to_end");
    assert_eq!(to_the_end.last(), Some(&2048), "{to_the_end:?}");
    let protocol = es_steps("  final_ppo_steps: 1000\n", "protocol");
    assert!(!protocol.is_empty());
    assert!(
        protocol.iter().all(|&s| s + 1000 <= 2048),
        "an ES phase in the last 1000 steps: {protocol:?}"
    );
    assert_eq!(protocol, to_the_end[..protocol.len()].to_vec());
    // The control's perturbed training starts change training, not the
    // held-out protocol's starts.
    let file = d.join("starts.yaml");
    let text = tiny(&d.join("results"), 1024, 4096)
        .replace("name: tiny", "name: starts")
        .replace("[eeppo, sac, eeppo_reuse]", "[ppo_fixed_ftg]")
        .replace(
            "  episode_steps: 100\n",
            "  episode_steps: 100\n  training_starts: {joint: 0.05, yaw: 0.1, linear_velocity: 0.1, angular_velocity: 0.1}\n",
        );
    std::fs::write(&file, &text).unwrap();
    run(&file);
    let plain = d.join("plain.yaml");
    std::fs::write(
        &plain,
        text.replace("name: starts", "name: plain").replace(
            "  training_starts: {joint: 0.05, yaw: 0.1, linear_velocity: 0.1, angular_velocity: 0.1}\n",
            "",
        ),
    )
    .unwrap();
    run(&plain);
    let train = |name: &str| {
        std::fs::read_to_string(d.join(format!("results/{name}/ppo_fixed_ftg/seed3/train.csv")))
            .unwrap()
    };
    assert_ne!(train("starts"), train("plain"));
    // Both perturbations at once are refused, naming both keys.
    let both = d.join("both.yaml");
    std::fs::write(
        &both,
        text.replace("name: starts", "name: both").replace(
            "  training_starts:",
            "  initial_joint_noise: 0.1\n  training_starts:",
        ),
    )
    .unwrap();
    let out = gaitlab().arg("experiment").arg(&both).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.contains("training_starts") && err.contains("initial_joint_noise"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// Issue 26's mechanism test and remedies. The placebo (`es_schedule.apply:
/// false`: the ES runs, PPO keeps the prior) learns exactly what the
/// fixed-FTG arm learns, so the ES reaches PPO only through the generator;
/// `es.method: random` adopts every iteration; `es.margin` adopts less
/// often than plain `best`; `es_schedule.stop_at_success: 0` stops the ES
/// after the first evaluation.
#[test]
fn the_es_reaches_ppo_only_through_the_generator_and_its_remedies_take() {
    let d = temp("mechanism");
    let run_one = |name: &str, alg: &str, extra_es: &str, extra_schedule: &str| -> PathBuf {
        let file = d.join(format!("{name}.yaml"));
        let text = tiny(&d.join("results"), 2048, 4096)
            .replace("name: tiny", &format!("name: {name}"))
            .replace("[eeppo, sac, eeppo_reuse]", &format!("[{alg}]"))
            .replace(
                "  episode_steps: 50\n",
                &format!("  episode_steps: 50\n{extra_es}"),
            )
            .replace(
                "  iterations: 1\n",
                &format!("  iterations: 3\n{extra_schedule}"),
            );
        std::fs::write(&file, text).unwrap();
        run(&file);
        d.join(format!("results/{name}/{alg}/seed3"))
    };
    let read = |p: PathBuf| std::fs::read_to_string(p).unwrap();
    let adopted = |job: &Path| -> Vec<bool> {
        let es = read(job.join("es.csv"));
        let mut lines = es.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let col = header.iter().position(|h| *h == "adopted").unwrap();
        lines
            .map(|l| l.split(',').nth(col).unwrap() == "true")
            .collect()
    };
    let fixed = run_one("fixed", "ppo_fixed_ftg", "", "");
    let placebo = run_one("placebo", "eeppo", "", "  apply: false\n");
    assert!(!adopted(&placebo).is_empty(), "the placebo's ES ran");
    // Every learning number equal; only the ES's own step count differs.
    let without_es_steps = |text: String| -> Vec<String> {
        text.lines()
            .map(|l| {
                let mut c: Vec<&str> = l.split(',').collect();
                c.remove(1);
                c.join(",")
            })
            .collect()
    };
    assert_eq!(
        without_es_steps(read(placebo.join("train.csv"))),
        without_es_steps(read(fixed.join("train.csv")))
    );
    assert_eq!(
        read(placebo.join("final_episodes.csv")),
        read(fixed.join("final_episodes.csv"))
    );
    let best = adopted(&run_one("best", "eeppo", "", ""));
    let random = adopted(&run_one("random", "eeppo", "  method: random\n", ""));
    assert!(random.iter().all(|a| *a) && random.len() == best.len());
    let strict = adopted(&run_one("strict", "eeppo", "  margin: 10.0\n", ""));
    assert!(
        strict.iter().filter(|a| **a).count() < best.iter().filter(|a| **a).count(),
        "best {best:?}, margin 10 {strict:?}"
    );
    let stopped = adopted(&run_one("stopped", "eeppo", "", "  stop_at_success: 0.0\n"));
    assert!(
        stopped.len() < best.len(),
        "{} of {}",
        stopped.len(),
        best.len()
    );
    // The placebo with an arm that feeds ES episodes to PPO is refused.
    let file = d.join("bad.yaml");
    std::fs::write(
        &file,
        tiny(&d.join("results"), 2048, 4096)
            .replace("  iterations: 1\n", "  iterations: 1\n  apply: false\n"),
    )
    .unwrap();
    let out = gaitlab().arg("experiment").arg(&file).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("es_schedule.apply") && err.contains("eeppo_reuse"),
        "{err}"
    );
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
