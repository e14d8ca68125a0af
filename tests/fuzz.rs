//! Fuzz-style: gaitlab's own files (experiment, settings and sensitivity
//! YAML, the A1's URDF, a finished job's CSV and JSON records, a final
//! policy) truncated, with flipped bytes, spliced or filled with garbage,
//! are read by the same functions the CLI uses. Each must give a result or
//! an error naming the file: never a panic.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

mod common;
use common::{copy_dir, mutations};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn temp(tag: &str) -> PathBuf {
    common::scratch("fuzz", tag)
}

/// Runs `read` on every mutation of `original` written to `path`; fails
/// on a panic, and on an error that does not name `path`'s file (or, for a
/// checkpoint, its directory).
fn no_panic(
    path: &Path,
    original: &[u8],
    n: usize,
    seed: u64,
    read: &dyn Fn(&Path) -> Result<(), String>,
) {
    let name = path.file_name().unwrap().to_string_lossy().to_string();
    let dir = path.parent().unwrap().to_string_lossy().to_string();
    for (k, bytes) in mutations(original, n, seed).into_iter().enumerate() {
        std::fs::write(path, &bytes).unwrap();
        let start = std::time::Instant::now();
        let result = catch_unwind(AssertUnwindSafe(|| read(path)));
        // Not a speed target: a read that takes this long is a hang (the
        // 200 k-deep YAML of issue 31 parsed for 109 s).
        assert!(
            start.elapsed() < std::time::Duration::from_secs(20),
            "{name}, mutation {k}: read for {:?}",
            start.elapsed()
        );
        match result {
            Ok(Ok(())) => {}
            Ok(Err(e)) => assert!(
                e.contains(&name) || (dir.ends_with("final_policy") && e.contains(&dir)),
                "{name}, mutation {k}: the error does not name the file: {e}"
            ),
            Err(_) => {
                let keep = path.with_extension("panicked");
                std::fs::write(&keep, &bytes).unwrap();
                panic!(
                    "{name}, mutation {k} panicked; input kept at {}",
                    keep.display()
                );
            }
        }
    }
}

#[test]
fn damaged_yaml_files_never_panic() {
    use gaitlab::experiment::ExperimentConfig;
    use gaitlab::results::sensitivity::SensitivityConfig;
    let d = temp("yaml");
    for (file, seed) in [("experiments/smoke.yaml", 1), ("experiments/sweep.yaml", 2)] {
        let original = std::fs::read(Path::new(ROOT).join(file)).unwrap();
        no_panic(&d.join("experiment.yaml"), &original, 150, seed, &|p| {
            ExperimentConfig::from_file(p)
                .map(|_| ())
                .map_err(|e| e.to_string())
        });
    }
    let original = std::fs::read(Path::new(ROOT).join("experiments/sim/metagym.yaml")).unwrap();
    no_panic(&d.join("settings.yaml"), &original, 150, 3, &|p| {
        gaitlab::robot::SimSetup::from_yaml_file(p)
            .map(|_| ())
            .map_err(|e| e.to_string())
    });
    // A robot spec: read, then matched against its URDF (motor joints,
    // feet, leg geometry).
    let original = std::fs::read(Path::new(ROOT).join("assets/aliengo/robot.yaml")).unwrap();
    no_panic(&d.join("robot.yaml"), &original, 150, 6, &|p| {
        let setup = gaitlab::robot::SimSetup::default()
            .with_robot(p)
            .map_err(|e| e.to_string())?;
        gaitlab::robot::Quadruped::load(&setup)
            .map(|_| ())
            .map_err(|e| e.to_string())
    });
    let original = std::fs::read(Path::new(ROOT).join("experiments/sensitivity.yaml")).unwrap();
    no_panic(&d.join("sensitivity.yaml"), &original, 150, 4, &|p| {
        SensitivityConfig::from_file(p)
            .map(|_| ())
            .map_err(|e| e.to_string())
    });
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn damaged_targets_files_never_panic() {
    let d = temp("targets");
    let rows: Vec<[f64; 12]> = (0..50)
        .map(|i| std::array::from_fn(|j| 0.1 * ((i * 12 + j) as f64).sin()))
        .collect();
    let path = d.join("targets.csv");
    gaitlab::robot::scenario::write_targets_csv(&path, &rows).unwrap();
    let original = std::fs::read(&path).unwrap();
    no_panic(&path, &original, 150, 7, &|p| {
        gaitlab::robot::scenario::read_targets_csv(p)
            .map(|_| ())
            .map_err(|e| e.to_string())
    });
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn damaged_urdf_files_never_panic() {
    let d = temp("urdf");
    let original = std::fs::read(Path::new(ROOT).join("assets/a1/a1.urdf")).unwrap();
    no_panic(&d.join("robot.urdf"), &original, 200, 5, &|p| {
        gaitlab::robot::Quadruped::new(gaitlab::robot::RobotSpec::a1(), p)
            .map(|_| ())
            .map_err(|e| e.to_string())
    });
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn damaged_results_and_policies_never_panic() {
    let d = temp("results");
    // One committed job, as an experiment of its own.
    let src = Path::new(ROOT).join("docs/results/sweep_paper");
    std::fs::copy(src.join("experiment.yaml"), d.join("experiment.yaml")).unwrap();
    let job = d.join("eeppo/seed3");
    copy_dir(&src.join("eeppo/seed3"), &job);
    for (i, file) in [
        "eval.csv",
        "final.json",
        "final_trajectory.csv",
        "train.csv",
        "final_episodes.csv",
        "eval_episodes.csv",
    ]
    .iter()
    .enumerate()
    {
        let path = job.join(file);
        let original = std::fs::read(&path).unwrap();
        no_panic(&path, &original, 40, 10 + i as u64, &|_| {
            gaitlab::results::tables::load(&d)
                .map(|_| ())
                .map_err(|e| e.to_string())
        });
        std::fs::write(&path, &original).unwrap();
    }
    // The final policy: its state.json and its tensors (as an older
    // checkpoint without a manifest, loadable only as `gaitlab rescore`
    // loads one, so that the parsers see the damage).
    let policy = job.join("final_policy");
    let _ = std::fs::remove_file(policy.join("manifest.json"));
    for (i, file) in ["state.json", "weights.safetensors"].iter().enumerate() {
        let path = policy.join(file);
        let original = std::fs::read(&path).unwrap();
        no_panic(&path, &original, 60, 20 + i as u64, &|_| {
            gaitlab::rl::checkpoint::allowing_unsealed(|| gaitlab::rl::learner::load(&policy, 8))
                .map(|_| ())
                .map_err(|e| e.to_string())
        });
        std::fs::write(&path, &original).unwrap();
    }
    let _ = std::fs::remove_dir_all(&d);
}
