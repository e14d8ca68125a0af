//! Fuzz-style: gaitlab's own files (experiment, settings and sensitivity
//! YAML, the A1's URDF, a finished job's CSV and JSON records, a final
//! policy) truncated, with flipped bytes, spliced or filled with garbage,
//! are read by the same functions the CLI uses. Each must give a result or
//! an error naming the file: never a panic.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn temp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("gaitlab-fuzz-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `n` damaged copies of `original`, of five kinds in turn.
fn mutations(original: &[u8], n: usize, seed: u64) -> Vec<Vec<u8>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|k| {
            let mut b = original.to_vec();
            let len = b.len().max(1);
            match k % 5 {
                0 => b.truncate(rng.gen_range(0..len)),
                1 => {
                    for _ in 0..rng.gen_range(1..8) {
                        let i = rng.gen_range(0..len).min(b.len().saturating_sub(1));
                        if !b.is_empty() {
                            b[i] ^= 1 << rng.gen_range(0..8);
                        }
                    }
                }
                2 => {
                    // A span replaced by printable garbage.
                    let i = rng.gen_range(0..len).min(b.len());
                    let j = (i + rng.gen_range(1..64)).min(b.len());
                    let junk: Vec<u8> = (i..j).map(|_| rng.gen_range(b' '..=b'~')).collect();
                    b.splice(i..j, junk);
                }
                3 => {
                    // A span repeated elsewhere (duplicated keys, elements).
                    let i = rng.gen_range(0..len).min(b.len());
                    let j = (i + rng.gen_range(1..200)).min(b.len());
                    let span = b[i..j].to_vec();
                    let at = rng.gen_range(0..=b.len());
                    b.splice(at..at, span);
                }
                _ => {
                    // Arbitrary bytes, not UTF-8.
                    let at = rng.gen_range(0..=b.len());
                    let junk: Vec<u8> = (0..rng.gen_range(1..32)).map(|_| rng.gen()).collect();
                    b.splice(at..at, junk);
                }
            }
            b
        })
        .collect()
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
        match catch_unwind(AssertUnwindSafe(|| read(path))) {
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
    use gaitlab::experiment::sensitivity::SensitivityConfig;
    use gaitlab::experiment::ExperimentConfig;
    let d = temp("yaml");
    for (file, seed) in [("experiments/smoke.yaml", 1), ("experiments/sweep.yaml", 2)] {
        let original = std::fs::read(Path::new(ROOT).join(file)).unwrap();
        no_panic(&d.join("experiment.yaml"), &original, 150, seed, &|p| {
            ExperimentConfig::from_file(p)
                .map(|_| ())
                .map_err(String::from)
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
            .map_err(String::from)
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

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &to.join(e.file_name()));
        } else {
            std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
        }
    }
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
            gaitlab::experiment::tables::load(&d)
                .map(|_| ())
                .map_err(String::from)
        });
        std::fs::write(&path, &original).unwrap();
    }
    // The final policy: its state.json and its tensors (as an older
    // checkpoint without a manifest, so that the parsers see the damage).
    let policy = job.join("final_policy");
    let _ = std::fs::remove_file(policy.join("manifest.json"));
    for (i, file) in ["state.json", "weights.safetensors"].iter().enumerate() {
        let path = policy.join(file);
        let original = std::fs::read(&path).unwrap();
        no_panic(&path, &original, 60, 20 + i as u64, &|_| {
            gaitlab::rl::learner::load(&policy, 8)
                .map(|_| ())
                .map_err(|e| e.to_string())
        });
        std::fs::write(&path, &original).unwrap();
    }
    let _ = std::fs::remove_dir_all(&d);
}
