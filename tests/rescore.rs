//! `gaitlab rescore`: a job recorded before gaits were classified gets the
//! same files a new run writes, only when the re-evaluation reproduces
//! every recorded number; a doctored record is refused and left alone.

use std::path::{Path, PathBuf};
use std::process::Command;

fn gaitlab() -> Command {
    Command::new(env!("CARGO_BIN_EXE_gaitlab"))
}

fn temp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("gaitlab-rescore-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run_ok(cmd: &mut Command) -> String {
    let out = cmd.output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(out.status.success(), "{err}");
    err
}

/// A finished tiny EEPPO job (one ES phase, 3 held-out starts).
fn tiny_job(d: &Path) -> PathBuf {
    let file = d.join("tiny.yaml");
    std::fs::write(
        &file,
        format!(
            "name: tiny\nresults: {}\nalgorithms: [eeppo]\nseeds: [2]\ntotal_steps: 1024\nnum_envs: 2\n\
             eval_every: 512\ncheckpoint_every: 4096\nenv:\n  episode_steps: 100\n\
             ppo:\n  hidden: [32, 32]\n  num_steps: 64\n  minibatch_size: 64\n  update_epochs: 2\n\
             es:\n  population: 3\n  episode_steps: 50\nes_schedule:\n  every_steps: 512\n  iterations: 1\n\
             evaluation:\n  episodes: 3\n",
            d.join("results").display()
        ),
    )
    .unwrap();
    run_ok(gaitlab().arg("experiment").arg(&file));
    d.join("results/tiny/eeppo/seed2")
}

/// Rewrites a job's records as a version before gaits wrote them.
fn strip_gaits(job: &Path) {
    let episodes = std::fs::read_to_string(job.join("final_episodes.csv")).unwrap();
    let old: String = episodes
        .lines()
        .map(|l| l.split(',').take(15).collect::<Vec<_>>().join(",") + "\n")
        .collect();
    std::fs::write(job.join("final_episodes.csv"), old).unwrap();
    let mut record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(job.join("final.json")).unwrap()).unwrap();
    let held_out = record["held_out"].as_object_mut().unwrap();
    assert!(held_out.remove("trot_success_rate").is_some());
    assert!(held_out.remove("gaits").is_some());
    record["evaluation"].as_object_mut().unwrap().remove("gait");
    std::fs::write(
        job.join("final.json"),
        serde_json::to_string_pretty(&record).unwrap(),
    )
    .unwrap();
    std::fs::remove_file(job.join("final_footfalls.csv")).unwrap();
}

#[test]
fn rescoring_an_old_record_gives_what_a_new_run_writes() {
    let d = temp("old");
    let job = tiny_job(&d);
    let files = ["final.json", "final_episodes.csv", "final_footfalls.csv"];
    let fresh: Vec<Vec<u8>> = files
        .iter()
        .map(|f| std::fs::read(job.join(f)).unwrap())
        .collect();
    let header = String::from_utf8_lossy(&fresh[1])
        .lines()
        .next()
        .unwrap()
        .to_string();
    assert!(header.contains(",trot_success,gait,frequency,"), "{header}");
    assert!(String::from_utf8_lossy(&fresh[2]).starts_with("t,FR,FL,RR,RL\n"));
    strip_gaits(&job);
    let err = run_ok(gaitlab().arg("rescore").arg(d.join("results/tiny")));
    assert!(err.contains("rescored") && err.contains("seed2"), "{err}");
    for (f, want) in files.iter().zip(&fresh) {
        assert_eq!(&std::fs::read(job.join(f)).unwrap(), want, "{f}");
    }
    // Once more: nothing left to add.
    let err = run_ok(gaitlab().arg("rescore").arg(d.join("results/tiny")));
    assert!(err.contains("unchanged"), "{err}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_record_the_policy_does_not_reproduce_is_refused_and_kept() {
    let d = temp("doctored");
    let job = tiny_job(&d);
    strip_gaits(&job);
    // One held-out return changed in the last digit.
    let episodes = std::fs::read_to_string(job.join("final_episodes.csv")).unwrap();
    let mut lines: Vec<String> = episodes.lines().map(String::from).collect();
    let mut cells: Vec<String> = lines[2].split(',').map(String::from).collect();
    let last = cells[1].pop().unwrap();
    cells[1].push(if last == '1' { '2' } else { '1' });
    lines[2] = cells.join(",");
    let doctored = lines.join("\n") + "\n";
    std::fs::write(job.join("final_episodes.csv"), &doctored).unwrap();
    let record = std::fs::read(job.join("final.json")).unwrap();
    // Rescoring that fails: its message.
    let refused = || {
        let out = gaitlab()
            .arg("rescore")
            .arg(d.join("results/tiny"))
            .output()
            .unwrap();
        assert!(!out.status.success());
        String::from_utf8_lossy(&out.stderr).to_string()
    };
    let err = refused();
    assert!(
        err.contains("seed2")
            && err.contains("final_episodes.csv line 3")
            && err.contains("does not reproduce"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_to_string(job.join("final_episodes.csv")).unwrap(),
        doctored
    );
    assert_eq!(std::fs::read(job.join("final.json")).unwrap(), record);
    assert!(!job.join("final_footfalls.csv").exists());
    // A changed final.json value is refused too, naming the key.
    std::fs::write(job.join("final_episodes.csv"), &episodes).unwrap();
    let mut v: serde_json::Value = serde_json::from_slice(&record).unwrap();
    v["held_out"]["mean_speed"] = serde_json::json!(9.5);
    std::fs::write(
        job.join("final.json"),
        serde_json::to_string_pretty(&v).unwrap(),
    )
    .unwrap();
    let err = refused();
    assert!(err.contains("final.json.held_out.mean_speed"), "{err}");
    let _ = std::fs::remove_dir_all(&d);
}
