//! `gaitlab transfer`: a committed walking policy played in MetaGym's real
//! A1GymEnv (tests/metagym/play.py) and in gaitlab's env from the same
//! headings, kept per policy, resumed rather than rerun, and refused when a
//! record does not fit the request.

use std::path::{Path, PathBuf};
use std::process::Command;

mod common;
use common::{copy_dir, scratch};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// A run directory holding one committed walking policy (the sweep's
/// fixed-FTG PPO, seed 1) and one that does not walk (EEPPO, seed 1).
fn run_dir() -> PathBuf {
    let run = scratch("transfer", "run");
    let sweep = Path::new(ROOT).join("docs/results/sweep");
    std::fs::copy(sweep.join("experiment.yaml"), run.join("experiment.yaml")).unwrap();
    for job in ["ppo_fixed_ftg/seed1", "eeppo/seed1"] {
        copy_dir(&sweep.join(job), &run.join(job));
    }
    run
}

/// `gaitlab transfer RUN --starts N --threads 1`.
fn transfer(run: &Path, starts: usize) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_gaitlab"))
        .current_dir(ROOT)
        .arg("transfer")
        .arg(run)
        .args(["--starts", &starts.to_string(), "--threads", "1"])
        .output()
        .unwrap()
}

fn record(run: &Path) -> serde_json::Value {
    let path = run.join("metagym/ppo_fixed_ftg/seed1/transfer.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn a_walking_policy_is_played_in_metagym_and_in_gaitlab_from_the_same_headings() {
    let run = run_dir();
    let out = transfer(&run, 2);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r = record(&run);
    // Only the walking policy is played: EEPPO seed 1 does not walk.
    assert!(!run.join("metagym/eeppo").exists());
    let (ours, theirs) = (
        r["gaitlab"].as_array().unwrap(),
        r["metagym"].as_array().unwrap(),
    );
    assert_eq!((ours.len(), theirs.len()), (2, 2), "{r}");
    assert_eq!(r["headings"].as_array().unwrap().len(), 2);
    for (g, m) in ours.iter().zip(theirs) {
        // This policy walks the 600 steps in both worlds faster than the
        // success speed (docs/results/sweep/metagym/transfer.md), and the
        // two worlds are two: their distances are not the same number.
        assert_eq!(
            (g["end"].as_str(), m["end"].as_str()),
            (Some("time_limit"), Some("time_limit"))
        );
        assert_eq!(
            (g["length"].as_u64(), m["length"].as_u64()),
            (Some(600), Some(600))
        );
        let (dg, dm) = (
            g["distance"].as_f64().unwrap(),
            m["distance"].as_f64().unwrap(),
        );
        assert!(dm > 0.5 * 15.6 && dg > 0.5 * 15.6, "{dg} {dm}");
        assert_ne!(dg, dm);
        // Each side's gait was classified from its own foot contacts.
        assert!(m["gait"].is_object(), "{m}");
    }
    let md = std::fs::read_to_string(run.join("metagym/transfer.md")).unwrap();
    let csv = std::fs::read_to_string(run.join("metagym/transfer.csv")).unwrap();
    assert!(
        md.contains("| ppo_fixed_ftg/seed1 | 1 | 1.00 | 1.00 | 1.00 |"),
        "{md}"
    );
    assert!(md.contains("(n = 1, an observation)"), "{md}");
    assert_eq!(csv.lines().count(), 1 + 3, "{csv}");
    let log = std::fs::read_to_string(run.join("metagym/transfer.log")).unwrap();
    assert_eq!(log.matches("gaitlab and MetaGym").count(), 1, "{log}");

    // Again: the record is read, not made again, and the tables are the same.
    let again = transfer(&run, 2);
    assert!(again.status.success());
    let log = std::fs::read_to_string(run.join("metagym/transfer.log")).unwrap();
    assert_eq!(log.matches("gaitlab and MetaGym").count(), 1, "{log}");
    assert_eq!(
        std::fs::read_to_string(run.join("metagym/transfer.md")).unwrap(),
        md
    );

    // A record made from 2 starts is not mixed into a table of 3.
    let more = transfer(&run, 3);
    let err = String::from_utf8_lossy(&more.stderr);
    assert!(!more.status.success());
    assert!(
        err.contains("transfer.json") && err.contains("from 2 starts"),
        "{err}"
    );

    // A damaged record is named, and nothing is written over it.
    let path = run.join("metagym/ppo_fixed_ftg/seed1/transfer.json");
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::write(&path, &text[..text.len() / 2]).unwrap();
    let bad = transfer(&run, 2);
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(
        !bad.status.success() && err.contains("transfer.json"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_to_string(&path).unwrap(),
        &text[..text.len() / 2]
    );
}
