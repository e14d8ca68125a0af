//! Reading finished runs: tables name a missing column, sensitivity repeats
//! the final evaluation, the report is one self-contained page.

mod common;

use common::experiment::*;
use std::path::Path;
use std::process::Command;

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
    // Off a terminal, each record computed is a line in the run's log.
    let log_lines = || {
        std::fs::read_to_string(exp.join("sensitivity/sensitivity.log"))
            .unwrap()
            .lines()
            .map(String::from)
            .collect::<Vec<_>>()
    };
    let logged = log_lines();
    assert_eq!(logged.len(), 2 * 3, "{logged:?}");
    assert!(
        logged[0].contains("[1/6] ppo_fixed_ftg/seed3 trained: success ")
            && logged[5].contains("[6/6] sac/seed3 old_world: success "),
        "{logged:?}"
    );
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
    // Only the record recomputed is logged again.
    let logged = log_lines();
    assert_eq!(logged.len(), 2 * 3 + 1, "{logged:?}");
    assert!(logged[6].contains("[4/6] sac/seed3 trained:"), "{logged:?}");
    // The sensitivity file is kept beside the records, and `gaitlab tables`
    // remakes the tables from the two alone (here after the tables are gone).
    assert_eq!(
        std::fs::read_to_string(exp.join("sensitivity/sensitivity.yaml")).unwrap(),
        std::fs::read_to_string(&variants).unwrap()
    );
    let md_path = exp.join("sensitivity/sensitivity.md");
    std::fs::remove_file(&md_path).unwrap();
    let out = gaitlab().arg("tables").arg(&exp).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(std::fs::read_to_string(&md_path).unwrap(), md);
    // A kept file that no longer parses is named, not skipped.
    std::fs::write(exp.join("sensitivity/sensitivity.yaml"), "starts: [\n").unwrap();
    let out = gaitlab().arg("tables").arg(&exp).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("sensitivity/sensitivity.yaml"),
        "{err}"
    );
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
