//! `gaitlab export` and its readers: python/gaitlab/policy.py (numpy only)
//! computes from the archive the actions and joint targets gaitlab
//! computes, on committed policies of both learners with the generator;
//! onnxruntime runs the ONNX model to gaitlab's actions.

use std::path::Path;
use std::process::Command;

mod common;
use common::stdout_of;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// `gaitlab export docs/results/JOB --format FORMAT --out OUT`.
fn export(job: &str, format: &str, out: &Path) {
    stdout_of(
        Command::new(env!("CARGO_BIN_EXE_gaitlab"))
            .current_dir(ROOT)
            .args([
                "export",
                &format!("docs/results/{job}"),
                "--format",
                format,
                "--out",
            ])
            .arg(out),
    );
}

/// Exports `job` (under docs/results) and runs the reader's check over the
/// archive's recorded episode; returns its JSON line.
fn exported_and_checked(job: &str) -> serde_json::Value {
    let dir = std::env::temp_dir().join(format!("gaitlab-export-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join(format!("{}.npz", job.replace('/', "_")));
    export(job, "npz", &out);
    let check = stdout_of(
        Command::new("python3")
            .arg(Path::new(ROOT).join("python/gaitlab/policy.py"))
            .arg(&out),
    );
    let _ = std::fs::remove_file(&out);
    serde_json::from_str(&check).unwrap()
}

#[test]
fn the_numpy_reader_acts_as_gaitlab_does_on_committed_policies() {
    // The long EEPPO (PPO, normalised observations, the generator) and a
    // SAC-ETG seed (SAC's squashed mean, the generator). The networks run
    // in float32 in both, summed in different orders: their actions agree
    // to float32 rounding; the generator and the IK are float64, the same
    // operations: they agree to the last bits.
    for job in ["sweep_long/eeppo/seed1", "sweep/sac_etg/seed1"] {
        let c = exported_and_checked(job);
        assert_eq!(c["steps"], 64, "{job}: {c}");
        let dev = |k: &str| c[k].as_f64().unwrap();
        assert!(dev("max_action_deviation") < 1e-6, "{job}: {c}");
        assert!(dev("max_target_deviation_rad") < 1e-6, "{job}: {c}");
        assert!(dev("max_generator_deviation_rad") < 1e-12, "{job}: {c}");
    }
}

#[test]
fn onnxruntime_runs_the_onnx_model_to_gaitlabs_actions() {
    // PPO's (normaliser in double, three float layers) and SAC's (no
    // normaliser, the mean sliced from the output and squashed).
    let dir = std::env::temp_dir().join(format!("gaitlab-onnx-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for job in ["sweep_long/eeppo/seed1", "sweep_long/sac/seed1"] {
        let name = job.replace('/', "_");
        let (onnx, npz) = (
            dir.join(format!("{name}.onnx")),
            dir.join(format!("{name}.npz")),
        );
        export(job, "onnx", &onnx);
        export(job, "npz", &npz);
        let check = stdout_of(
            Command::new("python3")
                .arg(Path::new(ROOT).join("python/tests/check_onnx.py"))
                .args([&onnx, &npz]),
        );
        let c: serde_json::Value = serde_json::from_str(&check).unwrap();
        assert_eq!(c["steps"], 64, "{job}: {c}");
        assert!(
            c["max_action_deviation"].as_f64().unwrap() < 1e-6,
            "{job}: {c}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
