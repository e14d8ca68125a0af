//! The Python package (python/), built from this tree with maturin and
//! installed into a scratch directory: gymnasium's env checker, the env
//! bit for bit against gaitlab's own record of an episode, the vector env
//! against the single one on 1 and 2 threads, and load_policy
//! (python/tests/test_env.py holds the claims).

use std::path::Path;
use std::process::Command;

mod common;
use common::stdout_of as run;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

#[test]
fn the_python_package_is_gaitlabs_env_and_passes_gymnasiums_checker() {
    let d = std::env::temp_dir().join(format!("gaitlab-python-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    let (wheels, site) = (d.join("wheels"), d.join("site"));
    run(Command::new("maturin")
        .current_dir(Path::new(ROOT).join("python"))
        .args(["build", "--release", "--quiet", "-o"])
        .arg(&wheels));
    let wheel = std::fs::read_dir(&wheels)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|x| x == "whl"))
        .expect("a wheel");
    run(Command::new("python3")
        .args(["-m", "pip", "install", "--quiet", "--no-deps", "--target"])
        .arg(&site)
        .arg(&wheel));
    let job = "docs/results/sweep_long/eeppo/seed1";
    let npz = d.join("policy.npz");
    run(Command::new(env!("CARGO_BIN_EXE_gaitlab"))
        .current_dir(ROOT)
        .args(["export", job, "--out"])
        .arg(&npz));
    let report = run(Command::new("python3")
        .current_dir(ROOT)
        .env("PYTHONPATH", &site)
        .env("GAITLAB", env!("CARGO_BIN_EXE_gaitlab"))
        .args(["-W", "ignore", "python/tests/test_env.py"])
        .arg(&npz)
        .arg(job));
    assert!(report.contains("bitwise: 64 steps equal"), "{report}");
    assert!(report.contains("all claims hold"), "{report}");
    let _ = std::fs::remove_dir_all(&d);
}
