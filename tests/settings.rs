//! Experiment files and a job's settings: bad files name the key and the
//! file, a job never resumes or reports under changed settings, and errors
//! say by their kind what failed.

mod common;

use common::experiment::*;

#[test]
fn bad_experiment_files_name_the_key_and_file() {
    let d = temp("bad");
    let cases = [
        (
            "unknown.yaml",
            tiny(&d, 1024, 512).replace("num_envs: 2", "num_envs: 2\nnum_env: 3"),
            "num_env",
        ),
        (
            "nested.yaml",
            tiny(&d, 1024, 512).replace("  update_epochs: 2", "  update_epoch: 2"),
            "update_epoch",
        ),
        (
            "value.yaml",
            tiny(&d, 1024, 512).replace("total_steps: 1024", "total_steps: lots"),
            "total_steps",
        ),
        (
            "alg.yaml",
            tiny(&d, 1024, 512).replace("[eeppo, sac, eeppo_reuse]", "[eeppo, dqn]"),
            "dqn",
        ),
        (
            "zero.yaml",
            tiny(&d, 1024, 512).replace("eval_every: 512", "eval_every: 0"),
            "eval_every",
        ),
        (
            "malformed.yaml",
            "name: [unclosed".to_string(),
            "malformed.yaml",
        ),
        // Values that used to panic or hang, refused before any work.
        (
            "steps0.yaml",
            tiny(&d, 1024, 512).replace("  num_steps: 64", "  num_steps: 0"),
            "ppo.num_steps",
        ),
        (
            "buffer0.yaml",
            tiny(&d, 1024, 512).replace("  buffer_size: 5000", "  buffer_size: 0"),
            "sac.buffer_size",
        ),
        (
            "updates.yaml",
            tiny(&d, 1024, 512).replace("  updates_per_step: 0.5", "  updates_per_step: 1e30"),
            "sac.updates_per_step",
        ),
        // A misspelt learner section: the settings and the sections listed.
        (
            "learner_typo.yaml",
            tiny(&d, 1024, 512).replace("\nppo:\n", "\nppoo:\n"),
            "unknown field `ppoo`",
        ),
        (
            "learner_typo_sections.yaml",
            tiny(&d, 1024, 512).replace("\nppo:\n", "\nppoo:\n"),
            "or a learner's section: ppo, sac",
        ),
        // A learner's own budget, once silently overridden by total_steps.
        (
            "ppo_budget.yaml",
            tiny(&d, 1024, 512).replace(
                "  update_epochs: 2",
                "  update_epochs: 2\n  total_steps: 5000",
            ),
            "ppo.total_steps: a job's budget is the file's total_steps",
        ),
        (
            "sac_budget.yaml",
            tiny(&d, 1024, 512).replace(
                "  buffer_size: 5000",
                "  buffer_size: 5000\n  total_steps: 5000",
            ),
            "sac.total_steps",
        ),
        (
            "twice.yaml",
            tiny(&d, 1024, 512).replace("seeds: [3]", "seeds: [3, 3]"),
            "listed twice",
        ),
        (
            "budget.yaml",
            tiny(&d, 1024, 512)
                .replace("total_steps: 1024", "total_steps: 1024\nbudgets:\n  ppo: 5"),
            "budgets.ppo",
        ),
        (
            "escape.yaml",
            tiny(&d, 1024, 512).replace("name: tiny", "name: .."),
            "plain directory name",
        ),
        // More memory than any machine has: refused before a world is built.
        (
            "memory.yaml",
            tiny(&d, 1024, 512).replace("  buffer_size: 5000", "  buffer_size: 100000000000"),
            "sac.buffer_size",
        ),
        // Nesting that makes the parser's time grow as its square.
        (
            "brackets.yaml",
            format!("name: {}{}", "[".repeat(200_000), "]".repeat(200_000)),
            "nested more than",
        ),
    ];
    for (name, text, needle) in cases {
        let p = d.join(name);
        std::fs::write(&p, text).unwrap();
        let out = gaitlab().arg("experiment").arg(&p).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{name} accepted");
        assert!(err.contains(name) && err.contains(needle), "{name}: {err}");
    }
    let out = gaitlab()
        .args(["experiment", "/nonexistent/x.yaml"])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent/x.yaml"));
    for command in ["render", "evaluate", "report"] {
        let out = gaitlab()
            .args([command, "/nonexistent/job"])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && err.contains("/nonexistent/job") && !err.contains("../.."),
            "{command}: {err}"
        );
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_job_never_resumes_or_reports_under_changed_settings() {
    let d = temp("changed");
    let file = d.join("tiny.yaml");
    let text = tiny(&d.join("results"), 512, 512).replace("[eeppo, sac, eeppo_reuse]", "[ppo]");
    std::fs::write(&file, &text).unwrap();
    run(&file);
    let final_json = d.join("results/tiny/ppo/seed3/final.json");
    let before = std::fs::read_to_string(&final_json).unwrap();
    // What only decides where jobs run may change.
    std::fs::write(&file, text.replace("parallel_jobs: 2", "parallel_jobs: 1")).unwrap();
    run(&file);
    let experiment_yaml = d.join("results/tiny/experiment.yaml");
    let settings = std::fs::read_to_string(&experiment_yaml).unwrap();
    // A setting that decides the numbers may not.
    let changed = text.replace("  update_epochs: 2", "  update_epochs: 3");
    std::fs::write(&file, &changed).unwrap();
    let out = gaitlab().arg("experiment").arg(&file).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "accepted a changed config");
    assert!(
        err.contains("ppo.update_epochs: 2 -> 3") && err.contains("--restart"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_to_string(&final_json).unwrap(),
        before,
        "nothing lost"
    );
    // The refused run left the experiment's settings file as it was (readers
    // of the finished job take its environment from there).
    assert_eq!(
        std::fs::read_to_string(&experiment_yaml).unwrap(),
        settings,
        "a refused run rewrote experiment.yaml"
    );
    // --restart runs it afresh under the new settings.
    let out = gaitlab()
        .arg("experiment")
        .arg(&file)
        .args(["--job", "ppo/seed3", "--restart"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_ne!(std::fs::read_to_string(&final_json).unwrap(), before);
    run(&file);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn errors_say_by_their_kind_what_failed() {
    use gaitlab::experiment::{ExperimentConfig, ExperimentError};
    use gaitlab::results::tables;
    let d = temp("typed");
    // A setting out of range: the file, and the key in the detail.
    let file = d.join("bad.yaml");
    std::fs::write(
        &file,
        tiny(&d, 1024, 512).replace("eval_every: 512", "eval_every: 0"),
    )
    .unwrap();
    match ExperimentConfig::from_file(&file) {
        Err(ExperimentError::File { what, path, detail }) => {
            assert_eq!((what, path.as_path()), ("experiment file", file.as_path()));
            assert!(detail.contains("eval_every"), "{detail}");
        }
        other => panic!("{other:?}"),
    }
    // A results directory that is not there.
    let missing = d.join("no_results");
    match tables::load(&missing) {
        Err(ExperimentError::File { what, path, .. }) => {
            assert_eq!((what, path), ("results directory", missing));
        }
        Err(other) => panic!("{other:?}"),
        Ok(_) => panic!("results from a directory that is not there"),
    }
    // A checkpoint no learner wrote: the learner layer's own error.
    match gaitlab::results::render::load_policy(&d.join("no_checkpoint"), 1) {
        Err(ExperimentError::Learner(_)) => {}
        Err(other) => panic!("{other:?}"),
        Ok(_) => panic!("loaded a checkpoint that is not there"),
    }
    let _ = std::fs::remove_dir_all(&d);
}
