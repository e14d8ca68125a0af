//! The cross-check against pybullet and MetaGym's real A1 env, through the
//! CLI a user runs. Needs pybullet and metagym (`bash .ci/setup` installs
//! them).

use std::path::PathBuf;
use std::process::Command;

use serde_json::Value;

#[test]
fn gaitlab_agrees_with_pybullet_and_metagym_bitwise() {
    let out = std::env::temp_dir().join(format!("gaitlab-crosscheck-{}", std::process::id()));
    let status = Command::new(env!("CARGO_BIN_EXE_gaitlab"))
        .args(["crosscheck", "--metagym", "--out"])
        .arg(&out)
        .status()
        .expect("run gaitlab crosscheck");
    assert!(status.success(), "gaitlab crosscheck failed");
    for file in [
        "crosscheck.md",
        "crosscheck.json",
        "env_layer.json",
        "divergence.svg",
        "divergence.png",
    ] {
        assert!(out.join(file).is_file(), "{file} written");
    }
    let json: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("crosscheck.json")).unwrap())
            .unwrap();
    let comparisons = json.as_array().unwrap();
    let asserted: Vec<&Value> = comparisons
        .iter()
        .filter(|c| c["asserted"].as_bool().unwrap())
        .collect();
    assert_eq!(
        asserted.len(),
        9,
        "both URDFs, the asset against pybullet's description (for the A1 and the Aliengo), \
         the default profile against plain pybullet, and both MetaGym worlds"
    );
    let aliengo = asserted
        .iter()
        .filter(|c| c["a"].as_str().unwrap().ends_with("-aliengo"))
        .count();
    assert_eq!(
        aliengo, 3,
        "the Aliengo: both URDFs and the one against the other"
    );
    let metagym: Vec<&&Value> = asserted
        .iter()
        .filter(|c| c["b"].as_str().unwrap().starts_with("metagym-"))
        .collect();
    assert_eq!(metagym.len(), 2, "MetaGym's default and etgrl_train worlds");
    for c in asserted {
        let label = c["label"].as_str().unwrap();
        let scenarios = c["scenarios"].as_array().unwrap();
        let names: Vec<&str> = scenarios
            .iter()
            .map(|s| s["scenario"].as_str().unwrap())
            .collect();
        if c["b"].as_str().unwrap().starts_with("metagym-") {
            assert_eq!(names, ["stand", "trot", "random"]);
        } else {
            assert_eq!(names, ["drop", "stand", "trot", "collapse", "random"]);
        }
        for s in scenarios {
            let name = s["scenario"].as_str().unwrap();
            let f = |k: &str| s[k].as_f64().unwrap();
            // Bitwise: every column (base pose in pybullet's convention,
            // Euler angles, velocities, joints, contacts, feet) of every step.
            assert!(
                s["first_difference"].is_null(),
                "{label} / {name}: first differs at step {} in {}",
                s["first_difference"],
                s["first_difference_column"]
            );
            assert_eq!(f("max_difference"), 0.0, "{label} / {name}");
            // The bound reached: built as pybullet builds it, gaitlab agrees
            // to round-off (bitwise on this machine).
            for key in [
                "max_position_error",
                "max_orientation_error",
                "max_joint_rms",
            ] {
                assert!(f(key) < 1e-9, "{label} / {name}: {key} = {:e}", f(key));
            }
            assert_eq!(
                f("contact_agreement"),
                1.0,
                "{label} / {name}: contacts agree"
            );
            // The minimum bounds.
            match name {
                "drop" => assert!(f("final_height_error") < 0.002, "{label}: settle height"),
                "stand" => assert!(f("max_joint_rms") < 0.01, "{label}: standing joints"),
                "trot" => {
                    assert!(
                        f("forward_b").abs() > 0.5,
                        "{label}: the open-loop trot moves forward"
                    );
                    assert!(
                        f("forward_relative_error") < 0.1,
                        "{label}: trot forward displacement"
                    );
                    assert!(
                        (f("mean_height_a") - f("mean_height_b")).abs() < 0.005,
                        "{label}: trot mean height"
                    );
                }
                _ => {}
            }
        }
    }
    // The env layer: gaitlab's etgrl layer against A1GymEnv with the ETG
    // wrapper. The joint targets differ by round-off (numpy's exp and OpenBLAS
    // in ETG's signal), so the states drift apart through contacts; until
    // then observation, reward and done agree to 1e-9, and where they first
    // do not, the state difference explains it.
    let env: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("env_layer.json")).unwrap())
            .unwrap();
    let env = env.as_array().unwrap();
    let runs: Vec<(String, String)> = env
        .iter()
        .map(|e| {
            (
                e["world"].as_str().unwrap().to_string(),
                e["scenario"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    for world in ["default", "etgrl_train"] {
        for scenario in ["etg_gait", "random_policy"] {
            assert!(
                runs.contains(&(world.to_string(), scenario.to_string())),
                "env layer ran {world} / {scenario}"
            );
        }
    }
    for e in env {
        let what = format!("env layer {} / {}", e["world"], e["scenario"]);
        let within = e["rows_within_tolerance"].as_u64().unwrap();
        // The reset observation and the first steps agree to 1e-9.
        assert!(within >= 15, "{what}: only {within} rows within 1e-9");
        assert!(
            e["explained_by_state"].as_bool().unwrap(),
            "{what}: {}",
            e["cause"]
        );
        assert!(
            e["target_difference_then"].as_f64().unwrap() < 1e-13,
            "{what}: the joint targets differ by round-off only"
        );
        // Resets and dones agree while the MDP agrees.
        if let Some(row) = e["desync"]["row"].as_u64() {
            assert!(row > within, "{what}: done differs at row {row}");
        }
    }
    let report = std::fs::read_to_string(out.join("crosscheck.md")).unwrap();
    assert!(report.contains("| trot |") && report.contains("pybullet_data/a1/a1.urdf"));
    assert!(report.contains("## Env layer"));
    let _ = std::fs::remove_dir_all(PathBuf::from(&out));
}
