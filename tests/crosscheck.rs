//! The cross-check against pybullet, MetaGym's real A1 env and MuJoCo's own
//! Python bindings, through the CLI a user runs. Needs pybullet, metagym
//! and the bindings (`bash .ci/setup` installs them).

use std::path::PathBuf;
use std::process::Command;

use serde_json::Value;

#[test]
fn gaitlab_agrees_with_pybullet_metagym_and_mujoco_bitwise() {
    let out = std::env::temp_dir().join(format!("gaitlab-crosscheck-{}", std::process::id()));
    let status = Command::new(env!("CARGO_BIN_EXE_gaitlab"))
        .args(["crosscheck", "--metagym", "--mujoco", "--out"])
        .arg(&out)
        .status()
        .expect("run gaitlab crosscheck");
    assert!(status.success(), "gaitlab crosscheck failed");
    for file in [
        "crosscheck.md",
        "crosscheck.json",
        "env_layer.json",
        "engines.json",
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
        11,
        "both URDFs, the asset against pybullet's description (for the A1 and the Aliengo), \
         the default profile against plain pybullet, both MetaGym worlds, and MuJoCo's \
         bindings for both robots"
    );
    let aliengo = asserted
        .iter()
        .filter(|c| c["a"].as_str().unwrap().ends_with("-aliengo"))
        .count();
    assert_eq!(
        aliengo, 4,
        "the Aliengo: both URDFs, the one against the other, and MuJoCo"
    );
    let mujoco = asserted
        .iter()
        .filter(|c| c["b"].as_str().unwrap().starts_with("mujoco-python-"))
        .count();
    assert_eq!(mujoco, 2, "MuJoCo's bindings on the A1 and the Aliengo");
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
            // The issue's minimum bounds.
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
    engines_differ_as_the_report_says(&out);
    let report = std::fs::read_to_string(out.join("crosscheck.md")).unwrap();
    assert!(report.contains("| trot |") && report.contains("pybullet_data/a1/a1.urdf"));
    assert!(report.contains("## Env layer"));
    assert!(
        report.contains("## MuJoCo: gaitlab's MuJoCo world against MuJoCo's own Python bindings")
    );
    assert!(report.contains(r#"{"bindings": "2.2.2", "library": "2.2.2"}"#));
    assert!(report.contains("## The engines side by side"));
    let _ = std::fs::remove_dir_all(PathBuf::from(&out));
}

/// Each statement of the engines section's "why" holds on the figures.
fn engines_differ_as_the_report_says(out: &std::path::Path) {
    let rows: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("engines.json")).unwrap()).unwrap();
    let rows = rows.as_array().unwrap();
    let robots: Vec<&str> = rows.iter().map(|r| r["robot"].as_str().unwrap()).collect();
    assert_eq!(robots, ["a1", "aliengo"]);
    for r in rows {
        let robot = r["robot"].as_str().unwrap();
        let stand = |engine: &str, cone: &str, friction: f64| -> f64 {
            r["stand_variants"]
                .as_array()
                .unwrap()
                .iter()
                .find(|v| {
                    v["engine"] == engine && v["cone"] == cone && v["ground_friction"] == friction
                })
                .unwrap_or_else(|| panic!("{robot}: {engine} {cone} {friction}"))["stand_height"]
                .as_f64()
                .unwrap()
        };
        // (1) Soft contacts: a few millimetres below Bullet.
        let sink = stand("bullet", "pyramid", 5.0) - stand("mujoco", "elliptic", 5.0);
        assert!(
            sink > 0.0 && sink < 0.01,
            "{robot}: MuJoCo's soft contacts sink {sink} m"
        );
        // (2) Bullet's stand does not follow the ground friction; MuJoCo's
        // pyramidal cone does, by centimetres at friction 5, and agrees with
        // the elliptic cone at friction 1.
        assert!((stand("bullet", "pyramid", 5.0) - stand("bullet", "pyramid", 1.0)).abs() < 1e-3);
        let pyramid = stand("mujoco", "elliptic", 5.0) - stand("mujoco", "pyramidal", 5.0);
        assert!(
            pyramid > 0.01,
            "{robot}: the pyramid at friction 5 sinks {pyramid} m more"
        );
        assert!(
            (stand("mujoco", "pyramidal", 1.0) - stand("mujoco", "elliptic", 1.0)).abs() < 1e-3
        );
        // The table's stand is the profile's: pyramidal, friction 5.
        let f = |engine: &str, key: &str| r[engine][key].as_f64().unwrap();
        assert_eq!(
            f("mujoco", "stand_height"),
            stand("mujoco", "pyramidal", 5.0)
        );
        // (3) Longer stance, slower settling, a little less ground; both trot.
        let duty = |engine: &str| -> f64 {
            r[engine]["trot_duty"]
                .as_array()
                .unwrap()
                .iter()
                .map(|d| d.as_f64().unwrap())
                .sum()
        };
        assert!(duty("mujoco") > duty("bullet"), "{robot}: duty factors");
        assert!(f("mujoco", "drop_settle_time") > f("bullet", "drop_settle_time"));
        let (tb, tm) = (f("bullet", "trot_distance"), f("mujoco", "trot_distance"));
        assert!(
            tm < tb && tm > 0.8 * tb,
            "{robot}: trot distance {tm} against {tb}"
        );
        for engine in ["bullet", "mujoco"] {
            assert_eq!(r[engine]["trot_gait"], "trot", "{robot}: {engine} trots");
        }
    }
}

#[test]
fn mujocos_defaults_are_its_own_not_copies_of_ours() {
    // Every MuJoCo setting gaitlab names, read from MuJoCo itself (a model
    // that sets nothing, through the official bindings): gaitlab's
    // defaults are MuJoCo's, and the profile departs only where its file
    // says (gravity -10 is MetaGym's; the friction rule is Bullet's).
    let out = Command::new("python3")
        .args(["tests/mujoco/replay.py", "--defaults"])
        .output()
        .expect("run tests/mujoco/replay.py");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let theirs: Value = serde_json::from_slice(&out.stdout).unwrap();
    let ours = serde_json::to_value(gaitlab::sim::MujocoSettings::default()).unwrap();
    for key in [
        "integrator",
        "cone",
        "solver",
        "iterations",
        "tolerance",
        "noslip_iterations",
        "impratio",
        "contact_solref",
        "contact_solimp",
        "condim",
        "margin",
        "limit_solref",
        "limit_solimp",
        "armature",
    ] {
        assert_eq!(
            ours[key], theirs[key],
            "{key}: gaitlab's default against MuJoCo's"
        );
    }
    let profile = gaitlab::robot::SimSetup::profile("mujoco").unwrap();
    assert_eq!(
        profile.engine.time_step,
        theirs["time_step"].as_f64().unwrap()
    );
    assert_eq!(theirs["gravity"], serde_json::json!([0.0, 0.0, -9.81]));
    assert_eq!(
        profile.engine.gravity,
        [0.0, 0.0, -10.0],
        "MetaGym's gravity"
    );
}
