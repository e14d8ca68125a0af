//! The ES's schedule inside a job: the last phase leaves PPO steps before
//! the final evaluation, and the ES reaches PPO only through the generator.

mod common;

use common::experiment::*;
use std::path::{Path, PathBuf};

/// Issue 26's protocol: `es_schedule.final_ppo_steps` keeps every ES phase
/// out of a job's last steps (so PPO updates the policy under the final
/// generator before the final evaluation), and `env.training_starts` makes
/// training resets perturbed (the fixed-FTG control); without them the ES
/// runs up to the end, as every earlier block did.
#[test]
fn the_last_es_phase_leaves_ppo_steps_before_the_final_evaluation() {
    let d = temp("final-ppo");
    let es_steps = |extra: &str, name: &str| -> Vec<u64> {
        let file = d.join(format!("{name}.yaml"));
        let text = tiny(&d.join("results"), 2048, 4096)
            .replace("name: tiny", &format!("name: {name}"))
            .replace("[eeppo, sac, eeppo_reuse]", "[eeppo]")
            .replace("  iterations: 1\n", &format!("  iterations: 1\n{extra}"));
        std::fs::write(&file, text).unwrap();
        run(&file);
        let es =
            std::fs::read_to_string(d.join(format!("results/{name}/eeppo/seed3/es.csv"))).unwrap();
        let mut lines = es.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let col = header.iter().position(|h| *h == "learner_steps").unwrap();
        lines
            .map(|l| l.split(',').nth(col).unwrap().parse().unwrap())
            .collect()
    };
    let to_the_end = es_steps("", "to_end");
    assert_eq!(to_the_end.last(), Some(&2048), "{to_the_end:?}");
    let protocol = es_steps("  final_ppo_steps: 1000\n", "protocol");
    assert!(!protocol.is_empty());
    assert!(
        protocol.iter().all(|&s| s + 1000 <= 2048),
        "an ES phase in the last 1000 steps: {protocol:?}"
    );
    assert_eq!(protocol, to_the_end[..protocol.len()].to_vec());
    // The control's perturbed training starts change training, not the
    // held-out protocol's starts.
    let file = d.join("starts.yaml");
    let text = tiny(&d.join("results"), 1024, 4096)
        .replace("name: tiny", "name: starts")
        .replace("[eeppo, sac, eeppo_reuse]", "[ppo_fixed_ftg]")
        .replace(
            "  episode_steps: 100\n",
            "  episode_steps: 100\n  training_starts: {joint: 0.05, yaw: 0.1, linear_velocity: 0.1, angular_velocity: 0.1}\n",
        );
    std::fs::write(&file, &text).unwrap();
    run(&file);
    let plain = d.join("plain.yaml");
    std::fs::write(
        &plain,
        text.replace("name: starts", "name: plain").replace(
            "  training_starts: {joint: 0.05, yaw: 0.1, linear_velocity: 0.1, angular_velocity: 0.1}\n",
            "",
        ),
    )
    .unwrap();
    run(&plain);
    let train = |name: &str| {
        std::fs::read_to_string(d.join(format!("results/{name}/ppo_fixed_ftg/seed3/train.csv")))
            .unwrap()
    };
    assert_ne!(train("starts"), train("plain"));
    // Both perturbations at once are refused, naming both keys.
    let both = d.join("both.yaml");
    std::fs::write(
        &both,
        text.replace("name: starts", "name: both").replace(
            "  training_starts:",
            "  initial_joint_noise: 0.1\n  training_starts:",
        ),
    )
    .unwrap();
    let out = gaitlab().arg("experiment").arg(&both).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.contains("training_starts") && err.contains("initial_joint_noise"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// Issue 26's mechanism test and remedies. The placebo (`es_schedule.apply:
/// false`: the ES runs, PPO keeps the prior) learns exactly what the
/// fixed-FTG arm learns, so the ES reaches PPO only through the generator;
/// `es.method: random` adopts every iteration; `es.margin` adopts less
/// often than plain `best`; `es_schedule.stop_at_success: 0` stops the ES
/// after the first evaluation.
#[test]
fn the_es_reaches_ppo_only_through_the_generator_and_its_remedies_take() {
    let d = temp("mechanism");
    let run_one = |name: &str, alg: &str, extra_es: &str, extra_schedule: &str| -> PathBuf {
        let file = d.join(format!("{name}.yaml"));
        let text = tiny(&d.join("results"), 2048, 4096)
            .replace("name: tiny", &format!("name: {name}"))
            .replace("[eeppo, sac, eeppo_reuse]", &format!("[{alg}]"))
            .replace(
                "  episode_steps: 50\n",
                &format!("  episode_steps: 50\n{extra_es}"),
            )
            .replace(
                "  iterations: 1\n",
                &format!("  iterations: 3\n{extra_schedule}"),
            );
        std::fs::write(&file, text).unwrap();
        run(&file);
        d.join(format!("results/{name}/{alg}/seed3"))
    };
    let read = |p: PathBuf| std::fs::read_to_string(p).unwrap();
    let adopted = |job: &Path| -> Vec<bool> {
        let es = read(job.join("es.csv"));
        let mut lines = es.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let col = header.iter().position(|h| *h == "adopted").unwrap();
        lines
            .map(|l| l.split(',').nth(col).unwrap() == "true")
            .collect()
    };
    let fixed = run_one("fixed", "ppo_fixed_ftg", "", "");
    let placebo = run_one("placebo", "eeppo", "", "  apply: false\n");
    assert!(!adopted(&placebo).is_empty(), "the placebo's ES ran");
    // Every learning number equal; only the ES's own step count differs.
    let without_es_steps = |text: String| -> Vec<String> {
        text.lines()
            .map(|l| {
                let mut c: Vec<&str> = l.split(',').collect();
                c.remove(1);
                c.join(",")
            })
            .collect()
    };
    assert_eq!(
        without_es_steps(read(placebo.join("train.csv"))),
        without_es_steps(read(fixed.join("train.csv")))
    );
    assert_eq!(
        read(placebo.join("final_episodes.csv")),
        read(fixed.join("final_episodes.csv"))
    );
    let best = adopted(&run_one("best", "eeppo", "", ""));
    let random = adopted(&run_one("random", "eeppo", "  method: random\n", ""));
    assert!(random.iter().all(|a| *a) && random.len() == best.len());
    let strict = adopted(&run_one("strict", "eeppo", "  margin: 10.0\n", ""));
    assert!(
        strict.iter().filter(|a| **a).count() < best.iter().filter(|a| **a).count(),
        "best {best:?}, margin 10 {strict:?}"
    );
    let stopped = adopted(&run_one("stopped", "eeppo", "", "  stop_at_success: 0.0\n"));
    assert!(
        stopped.len() < best.len(),
        "{} of {}",
        stopped.len(),
        best.len()
    );
    // The placebo with an arm that feeds ES episodes to PPO is refused.
    let file = d.join("bad.yaml");
    std::fs::write(
        &file,
        tiny(&d.join("results"), 2048, 4096)
            .replace("  iterations: 1\n", "  iterations: 1\n  apply: false\n"),
    )
    .unwrap();
    let out = gaitlab().arg("experiment").arg(&file).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("es_schedule.apply") && err.contains("eeppo_reuse"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// Issue 26's third remedy: `es_schedule.refit_critic` refits the critic
/// under the new generator after every ES phase. One row per phase in
/// critic_refit.csv, its steps not learner steps (train.csv's steps are the
/// plain EEPPO's), the learning changed by it, and a run killed after a
/// checkpoint resumes to the same numbers. An off-policy arm with an ES
/// would have no critic to refit: refused by name.
#[test]
fn a_critic_refit_after_each_es_phase_is_logged_changes_learning_and_resumes_exactly() {
    let d = temp("refit");
    let file = |name: &str, extra: &str| -> PathBuf {
        let path = d.join(format!("{name}.yaml"));
        let text = tiny(&d.join(name), 4096, 512)
            .replace("[eeppo, sac, eeppo_reuse]", "[eeppo]")
            .replace("  iterations: 1\n", &format!("  iterations: 1\n{extra}"));
        std::fs::write(&path, text).unwrap();
        path
    };
    let read = |p: PathBuf| std::fs::read_to_string(p).unwrap();
    let column = |text: &str, name: &str| -> Vec<String> {
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let col = header.iter().position(|h| *h == name).unwrap();
        lines
            .map(|l| l.split(',').nth(col).unwrap().to_string())
            .collect()
    };
    run(&file("plain", ""));
    let straight = file("straight", "  refit_critic: 1\n");
    run(&straight);
    let job = |run: &str| d.join(run).join("tiny/eeppo/seed3");
    let refits = read(job("straight").join("critic_refit.csv"));
    let mut phases = column(&read(job("straight").join("es.csv")), "learner_steps");
    phases.dedup();
    assert_eq!(column(&refits, "learner_steps"), phases, "{refits}");
    // num_steps 64 on 2 environments, one rollout per refit.
    assert!(column(&refits, "env_steps").iter().all(|s| s == "128"));
    // PPO's value loss before each phase and the refit's on its first
    // rollout, the like-for-like pair, are recorded.
    for c in ["ppo_value_loss_before", "first_rollout_value_loss"] {
        assert!(
            column(&refits, c)
                .iter()
                .all(|v| v.parse::<f64>().is_ok_and(|v| v > 0.0)),
            "{c}: {refits}"
        );
    }
    // TensorBoard's file has each phase's ES scores and each refit's
    // losses at the phase's learner step, the values of the CSV files.
    let events = gaitlab::experiment::events::decode(
        &std::fs::read(job("straight").join(gaitlab::experiment::events::EVENTS)).unwrap(),
    )
    .unwrap();
    let logged = |tag: &str| -> Vec<(String, f32)> {
        events
            .iter()
            .flat_map(|e| {
                e.values
                    .iter()
                    .filter(|(t, _)| t == tag)
                    .map(move |(_, v)| (e.step.to_string(), *v))
            })
            .collect()
    };
    let csv_as_f32 = |text: &str, name: &str| -> Vec<(String, f32)> {
        column(text, "learner_steps")
            .into_iter()
            .zip(
                column(text, name)
                    .iter()
                    .map(|v| v.parse::<f64>().unwrap() as f32),
            )
            .collect()
    };
    for (tag, name) in [
        ("refit/first_value_loss", "first_value_loss"),
        ("refit/last_value_loss", "last_value_loss"),
        ("refit/first_rollout_value_loss", "first_rollout_value_loss"),
    ] {
        // critic_refit.csv rounds to 6 decimals; the event keeps an f32.
        let (got, want) = (logged(tag), csv_as_f32(&refits, name));
        assert_eq!(got.len(), want.len(), "{tag}");
        for ((gs, gv), (ws, wv)) in got.iter().zip(&want) {
            assert!(
                gs == ws && (gv - wv).abs() <= 1e-6 + 1e-5 * wv.abs(),
                "{tag}: {got:?} against {want:?}"
            );
        }
    }
    // One ES event per phase: its last iteration's scores (es.csv's last
    // row at that step).
    let es = read(job("straight").join("es.csv"));
    let mut last_of_phase = csv_as_f32(&es, "best_sample");
    last_of_phase.reverse();
    last_of_phase.dedup_by(|later, earlier| later.0 == earlier.0);
    last_of_phase.reverse();
    let got = logged("es/best_sample_return");
    assert_eq!(got.len(), phases.len(), "{got:?}");
    for ((gs, gv), (ws, wv)) in got.iter().zip(&last_of_phase) {
        assert!(
            gs == ws && (gv - wv).abs() <= 1e-3 + 1e-5 * wv.abs(),
            "{got:?} against {last_of_phase:?}"
        );
    }
    let record: serde_json::Value =
        serde_json::from_str(&read(job("straight").join("final.json"))).unwrap();
    assert_eq!(record["critic_refit_steps"], 128 * phases.len() as u64);
    let plain_train = read(job("plain").join("train.csv"));
    let refit_train = read(job("straight").join("train.csv"));
    assert_eq!(
        column(&refit_train, "learner_steps"),
        column(&plain_train, "learner_steps")
    );
    assert_ne!(refit_train, plain_train, "the refit changed nothing");
    assert!(!job("plain").join("critic_refit.csv").exists());
    // The run's tables split the refits by whether the phase moved the
    // generator, one row per seed; a run without refits has no such table.
    let table = read(d.join("straight/tiny/tables/critic_refit.csv"));
    assert_eq!(column(&table, "seed"), ["3"], "{table}");
    assert!(!d.join("plain/tiny/tables/critic_refit.csv").exists());
    assert!(!read(job("plain").join("final.json")).contains("critic_refit_steps"));
    // Killed after its first checkpoint, resumed: the same numbers.
    let killed = file("killed", "  refit_critic: 1\n");
    let mut child = gaitlab()
        .arg("experiment")
        .arg(&killed)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    wait_for_checkpoint(&job("killed").join("checkpoint/state.json"));
    child.kill().unwrap();
    child.wait().unwrap();
    run(&killed);
    same_numbers(
        &d.join("straight/tiny"),
        &d.join("killed/tiny"),
        &["eeppo/seed3"],
        "a refitting run killed and resumed",
    );
    assert_eq!(read(job("killed").join("critic_refit.csv")), refits);
    // SAC with the ES (sac_etg): refused, naming the key and the arm.
    let sac = d.join("sac.yaml");
    std::fs::write(
        &sac,
        read(straight.clone()).replace("algorithms: [eeppo]", "algorithms: [eeppo, sac_etg]"),
    )
    .unwrap();
    let out = gaitlab().arg("experiment").arg(&sac).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success()
            && err.contains("es_schedule.refit_critic")
            && err.contains("sac_etg"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&d);
}
