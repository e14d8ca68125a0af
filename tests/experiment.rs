//! Running experiments end to end through the CLI: every output file, a
//! run killed with SIGKILL and restarted equals an uninterrupted one, the
//! same numbers on one thread or two, archives, any working directory,
//! another robot, and every committed experiment file.

mod common;

use common::experiment::*;
use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::Duration;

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
    wait_for_checkpoint(&ckpt);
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
    same_numbers(
        &dirs[0],
        &dirs[1],
        &["eeppo/seed3", "sac/seed3"],
        "1 thread against 2",
    );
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
fn every_committed_experiment_file_is_valid_and_the_smoke_run_writes_its_outputs() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    // experiments/*.yaml and the blocks' folders (experiments/claims/);
    // experiments/sim/ holds world profiles, not experiments,
    // experiments/sensitivity*.yaml sensitivity files and
    // experiments/claims/verdicts.yaml a comparisons file (each checked as
    // such).
    let sensitivity = |p: &Path| {
        p.file_name()
            .is_some_and(|n| n.to_string_lossy().starts_with("sensitivity"))
    };
    let verdicts = root.join("experiments/claims/verdicts.yaml");
    gaitlab::results::verdicts::read(&verdicts)
        .unwrap_or_else(|e| panic!("{}: {e}", verdicts.display()));
    let all_yaml = |dir: PathBuf| -> Vec<PathBuf> {
        std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
            .collect()
    };
    let sensitivity_files: Vec<PathBuf> = all_yaml(root.join("experiments"))
        .into_iter()
        .filter(|p| sensitivity(p))
        .collect();
    assert!(sensitivity_files.len() >= 2, "{sensitivity_files:?}");
    for f in &sensitivity_files {
        gaitlab::results::sensitivity::SensitivityConfig::from_file(f)
            .unwrap_or_else(|e| panic!("{}: {e}", f.display()));
    }
    let yaml_in = |dir: PathBuf| -> Vec<PathBuf> {
        all_yaml(dir)
            .into_iter()
            .filter(|p| !sensitivity(p) && *p != verdicts)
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
fn the_mujoco_world_trains_resumes_and_evaluates_the_same_on_any_thread_count() {
    // `env.sim: mujoco`: the same learners and env layers in the second
    // engine. Straight through on one thread, and on two killed after its
    // first checkpoint and resumed, the numbers are the same; `gaitlab
    // evaluate` repeats the final held-out evaluation.
    let d = temp("mujoco");
    let text = |results: &Path| {
        tiny(results, 1024, 256)
            .replace("[eeppo, sac, eeppo_reuse]", "[eeppo, sac]")
            .replace(
                "env:\n  episode_steps: 100\n",
                "env:\n  episode_steps: 100\n  sim: mujoco\n",
            )
    };
    let (straight, killed) = (d.join("straight.yaml"), d.join("killed.yaml"));
    std::fs::write(&straight, text(&d.join("a"))).unwrap();
    std::fs::write(&killed, text(&d.join("b"))).unwrap();
    run_with(&straight, &["--threads", "1"]);
    let mut child = gaitlab()
        .arg("experiment")
        .arg(&killed)
        .args(["--threads", "2"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let ckpt = d.join("b/tiny/eeppo/seed3/checkpoint/state.json");
    wait_for_checkpoint(&ckpt);
    child.kill().unwrap();
    let _ = child.wait();
    run_with(&killed, &["--threads", "2"]);
    let dirs = [d.join("a/tiny"), d.join("b/tiny")];
    let resolved: serde_yaml_ng::Value =
        serde_yaml_ng::from_str(&std::fs::read_to_string(dirs[0].join("experiment.yaml")).unwrap())
            .unwrap();
    let sim = &resolved["env"]["sim"];
    assert_eq!(
        sim["mujoco"]["solver"].as_str(),
        Some("newton"),
        "the MuJoCo world"
    );
    assert_eq!(
        sim["ground"]["lateral_friction"].as_f64(),
        Some(5.0),
        "MetaGym's world"
    );
    same_numbers(
        &dirs[0],
        &dirs[1],
        &["eeppo/seed3", "sac/seed3"],
        "straight on 1 thread against killed and resumed on 2",
    );
    let job = dirs[0].join("eeppo/seed3");
    let out = gaitlab()
        .arg("evaluate")
        .arg(&job)
        .args(["--out"])
        .arg(d.join("evaluate"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let final_json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(job.join("final.json")).unwrap()).unwrap();
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("evaluate/summary.json")).unwrap())
            .unwrap();
    assert_eq!(
        summary["success_rate"], final_json["held_out"]["success_rate"],
        "evaluate repeats the final held-out evaluation in the job's world"
    );
    assert_eq!(
        summary["mean_return"],
        final_json["held_out"]["mean_return"]
    );
    let _ = std::fs::remove_dir_all(&d);
}
