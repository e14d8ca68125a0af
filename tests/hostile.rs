//! Issue 31's hostile trials, one claim each: results nobody can mislabel,
//! corrupt or overwrite. Every reproduction of the issue gives a clear
//! error, or a correct run with the right labels; none hangs (each command
//! runs under a deadline).

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::{copy_dir, line_edits, mutations};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn temp(tag: &str) -> PathBuf {
    common::scratch("hostile", tag)
}

/// Runs gaitlab with `args` in `dir`, killed after `deadline`.
fn gaitlab_in(dir: &Path, args: &[&str], deadline: Duration) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_gaitlab"))
        .current_dir(dir)
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            return child.wait_with_output().unwrap();
        }
        if start.elapsed() > deadline {
            let _ = child.kill();
            let out = child.wait_with_output().unwrap();
            panic!(
                "gaitlab {args:?} ran past {deadline:?} (a hang): {}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn gaitlab(dir: &Path, args: &[&str]) -> Output {
    gaitlab_in(dir, args, Duration::from_secs(300))
}

fn ok(out: &Output) -> String {
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "failed: {err}");
    err
}

/// The error of a refused command (and that it was refused).
fn refused(out: &Output) -> String {
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!out.status.success(), "accepted: {err}");
    assert!(!err.contains("panicked"), "a panic: {err}");
    err
}

/// The issue's `kq.yaml`: a tiny EEPPO + SAC experiment, its robot files
/// copied beside it (so that a trial may edit them).
fn kq(d: &Path, algorithms: &str) -> PathBuf {
    for f in ["robot.yaml", "a1.urdf"] {
        std::fs::copy(
            Path::new(ROOT).join("assets/a1").join(f),
            d.join(format!("kq_{f}")),
        )
        .unwrap();
    }
    // Paths relative to `d` (every run here starts in it): the file's
    // bytes, and so what a seeded mutation of them hits, do not depend on
    // where the checkout is.
    let text = format!(
        "name: kq\nresults: results\nalgorithms: [{algorithms}]\nseeds: [0]\ntotal_steps: 512\nnum_envs: 2\n\
         parallel_jobs: 1\neval_every: 512\ncheckpoint_every: 512\n\
         env:\n  episode_steps: 100\n  sim:\n    profile: metagym\n    robot: kq_robot.yaml\n    urdf: kq_a1.urdf\n\
         ppo:\n  hidden: [16, 16]\n  num_steps: 64\n  minibatch_size: 64\n  update_epochs: 1\n\
         sac:\n  hidden: [16, 16]\n  learning_starts: 200\n  batch_size: 32\n  buffer_size: 2000\n  updates_per_step: 0.25\n\
         es:\n  population: 2\n  episode_steps: 20\nes_schedule:\n  every_steps: 512\n  iterations: 1\n\
         evaluation:\n  episodes: 2\n"
    );
    let file = d.join("kq.yaml");
    std::fs::write(&file, text).unwrap();
    file
}

fn edit(path: &Path, from: &str, to: &str) {
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.contains(from), "{} has no {from:?}", path.display());
    std::fs::write(path, text.replacen(from, to, 1)).unwrap();
}

#[test]
fn a_setting_refuses_only_the_jobs_whose_numbers_it_decides() {
    // Issue 31, item 2.
    let d = temp("sections");
    let file = kq(&d, "eeppo, sac");
    let f = file.to_str().unwrap();
    ok(&gaitlab(&d, &["experiment", f]));
    let finals: Vec<String> = ["eeppo", "sac"]
        .iter()
        .map(|a| {
            std::fs::read_to_string(d.join(format!("results/kq/{a}/seed0/final.json"))).unwrap()
        })
        .collect();
    // SAC's learning rate does not decide EEPPO's numbers, nor the ES's SAC's.
    edit(
        &file,
        "  learning_starts: 200",
        "  learning_starts: 200\n  learning_rate: 0.001",
    );
    ok(&gaitlab(&d, &["experiment", f, "--job", "eeppo/seed0"]));
    let err = refused(&gaitlab(&d, &["experiment", f]));
    assert!(
        err.contains("sac.learning_rate") && err.contains("sac/seed0"),
        "{err}"
    );
    assert!(
        !err.contains("eeppo/seed0 --restart"),
        "EEPPO was refused too: {err}"
    );
    edit(&file, "  learning_rate: 0.001", "");
    edit(&file, "  population: 2", "  population: 3");
    ok(&gaitlab(&d, &["experiment", f, "--job", "sac/seed0"]));
    let err = refused(&gaitlab(&d, &["experiment", f]));
    assert!(err.contains("es.population: 2 -> 3"), "{err}");
    // Restarting the job it decides lets a plain run through again.
    ok(&gaitlab(
        &d,
        &["experiment", f, "--job", "eeppo/seed0", "--restart"],
    ));
    ok(&gaitlab(&d, &["experiment", f]));
    let sac = std::fs::read_to_string(d.join("results/kq/sac/seed0/final.json")).unwrap();
    assert_eq!(sac, finals[1], "the untouched SAC job kept its results");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn robot_files_settings_and_policies_are_checked_before_anything_acts_with_them() {
    // Issue 31, items 3, 4 and 8 (a policy of another learner, an
    // unfinished job's path).
    let d = temp("integrity");
    let file = kq(&d, "eeppo, sac");
    let f = file.to_str().unwrap();
    ok(&gaitlab(&d, &["experiment", f]));
    let job = d.join("results/kq/eeppo/seed0");
    let j = job.to_str().unwrap();
    let verify = |d: &Path| gaitlab(d, &["verify", d.join("results").to_str().unwrap()]);
    let report = String::from_utf8_lossy(&verify(&d).stdout).into_owned();
    assert!(
        report.contains("2 jobs: 2 fully checked, 0 inconsistent"),
        "{report}"
    );

    // An edited link mass: the finished job is not acted with, a resume
    // is refused, verify names it.
    let urdf = d.join("kq_a1.urdf");
    let original = std::fs::read_to_string(&urdf).unwrap();
    edit(&urdf, "<mass value=\"4.713\"", "<mass value=\"5.713\"");
    let err = refused(&gaitlab(&d, &["evaluate", j, "--starts", "1"]));
    assert!(err.contains("robot_files.urdf"), "{err}");
    let err = refused(&gaitlab(&d, &["experiment", f]));
    assert!(err.contains("robot_files.urdf"), "{err}");
    let out = verify(&d);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).contains("INCONSISTENT"));
    std::fs::write(&urdf, &original).unwrap();
    ok(&gaitlab(
        &d,
        &[
            "evaluate",
            j,
            "--starts",
            "1",
            "--out",
            d.join("ev").to_str().unwrap(),
        ],
    ));

    // A final policy without its manifest, with an empty one, with a file
    // it does not list, or doctored: refused; `rescore` seals one that
    // reproduces the job's records.
    let policy = job.join("final_policy");
    let manifest = std::fs::read_to_string(policy.join("manifest.json")).unwrap();
    std::fs::remove_file(policy.join("manifest.json")).unwrap();
    let err = refused(&gaitlab(&d, &["evaluate", j, "--starts", "1"]));
    assert!(err.contains("no manifest.json"), "{err}");
    let out = ok(&gaitlab(
        &d,
        &["rescore", d.join("results/kq").to_str().unwrap()],
    ));
    assert!(out.contains("final_policy sealed"), "{out}");
    ok(&gaitlab(
        &d,
        &[
            "evaluate",
            j,
            "--starts",
            "1",
            "--out",
            d.join("ev").to_str().unwrap(),
        ],
    ));
    std::fs::write(
        policy.join("manifest.json"),
        r#"{"format": 1, "files": {}}"#,
    )
    .unwrap();
    let err = refused(&gaitlab(&d, &["evaluate", j, "--starts", "1"]));
    assert!(err.contains("lists no weights.safetensors"), "{err}");
    std::fs::write(policy.join("manifest.json"), &manifest).unwrap();
    std::fs::write(policy.join("extra.f32"), [0u8; 8]).unwrap();
    let err = refused(&gaitlab(&d, &["evaluate", j, "--starts", "1"]));
    assert!(err.contains("not in the checkpoint's manifest"), "{err}");
    std::fs::remove_file(policy.join("extra.f32")).unwrap();
    let state = policy.join("state.json");
    let text = std::fs::read_to_string(&state).unwrap();
    // Still valid JSON, other bytes: a doctored counter or weight.
    std::fs::write(&state, format!("{text} ")).unwrap();
    let err = refused(&gaitlab(&d, &["evaluate", j, "--starts", "1"]));
    assert!(err.contains("corrupt"), "{err}");
    std::fs::write(&state, &text).unwrap();

    // SAC's policy in EEPPO's directory.
    let sac_policy = d.join("results/kq/sac/seed0/final_policy");
    std::fs::rename(&policy, d.join("eeppo_policy")).unwrap();
    copy_dir(&sac_policy, &policy);
    let err = refused(&gaitlab(&d, &["evaluate", j, "--starts", "1"]));
    assert!(
        err.contains("a sac policy") && err.contains("eeppo/seed0"),
        "{err}"
    );
    std::fs::remove_dir_all(&policy).unwrap();
    std::fs::rename(d.join("eeppo_policy"), &policy).unwrap();

    // A copied job directory is not another seed.
    copy_dir(&job, &d.join("results/kq/eeppo/seed7"));
    let err = refused(&gaitlab(
        &d,
        &["tables", d.join("results/kq").to_str().unwrap()],
    ));
    assert!(
        err.contains("eeppo/seed0, in the directory of another job"),
        "{err}"
    );
    let err = refused(&gaitlab(
        &d,
        &[
            "evaluate",
            d.join("results/kq/eeppo/seed7").to_str().unwrap(),
        ],
    ));
    assert!(err.contains("seed: 0 -> 7"), "{err}");
    std::fs::remove_dir_all(d.join("results/kq/eeppo/seed7")).unwrap();

    // An unfinished job: its path is named, not `.../../experiment.yaml`;
    // without job_config.json it does not resume under today's settings.
    let sac = d.join("results/kq/sac/seed0");
    std::fs::remove_file(sac.join("final.json")).unwrap();
    std::fs::rename(sac.join("final_policy"), sac.join("checkpoint")).unwrap();
    let err = refused(&gaitlab(&d, &["evaluate", sac.to_str().unwrap()]));
    assert!(
        err.contains("has not finished") && err.contains("sac/seed0/checkpoint"),
        "{err}"
    );
    std::fs::remove_file(sac.join("job_config.json")).unwrap();
    let err = refused(&gaitlab(&d, &["experiment", f, "--job", "sac/seed0"]));
    assert!(err.contains("no job_config.json"), "{err}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn results_are_read_whole_finite_and_from_their_own_directories() {
    // Issue 31, items 5, 8 (tables) and 10 (tables of a job directory,
    // Table 1's title), and two runs on one directory (item 9).
    let d = temp("tables");
    let file = kq(&d, "eeppo, sac");
    let f = file.to_str().unwrap();
    // Two runs at once, one job each at a time: both finish every job
    // (waiting for the other's) and both write the tables.
    let mut children: Vec<_> = (0..2)
        .map(|_| {
            Command::new(env!("CARGO_BIN_EXE_gaitlab"))
                .current_dir(&d)
                .args(["experiment", f])
                .stdout(Stdio::null())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    for c in children.drain(..) {
        let out = c.wait_with_output().unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let run = d.join("results/kq");
    let r = run.to_str().unwrap();
    let table1 = std::fs::read_to_string(run.join("tables/table1.md")).unwrap();
    assert!(
        table1.starts_with("# Table 1: roll and pitch over a 100-step"),
        "{table1}"
    );

    // A symlink planted in the results tree is replaced, never followed.
    let outside = d.join("precious.txt");
    std::fs::write(&outside, "keep me").unwrap();
    std::fs::remove_file(run.join("tables/table1.md")).unwrap();
    std::os::unix::fs::symlink(&outside, run.join("tables/table1.md")).unwrap();
    ok(&gaitlab(&d, &["tables", r]));
    assert_eq!(std::fs::read_to_string(&outside).unwrap(), "keep me");
    assert!(std::fs::symlink_metadata(run.join("tables/table1.md"))
        .unwrap()
        .is_file());

    // A job directory for tables is named as such.
    let err = refused(&gaitlab(
        &d,
        &["tables", run.join("eeppo/seed0").to_str().unwrap()],
    ));
    assert!(
        err.contains("a job directory") && err.contains("give its run directory"),
        "{err}"
    );

    // An empty or non-finite eval.csv is an error naming the file.
    let eval = run.join("eeppo/seed0/eval.csv");
    let text = std::fs::read_to_string(&eval).unwrap();
    std::fs::write(&eval, text.lines().next().unwrap().to_string() + "\n").unwrap();
    let err = refused(&gaitlab(&d, &["tables", r]));
    assert!(
        err.contains("eval.csv") && err.contains("no evaluation rows"),
        "{err}"
    );
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let cells: Vec<&str> = lines[1].split(',').collect();
    let nan_row = std::iter::once("NaN")
        .chain(cells[1..].iter().copied())
        .collect::<Vec<_>>()
        .join(",");
    lines[1] = nan_row;
    std::fs::write(&eval, lines.join("\n") + "\n").unwrap();
    let err = refused(&gaitlab(&d, &["tables", r]));
    assert!(err.contains("eval.csv") && err.contains("NaN"), "{err}");
    std::fs::write(&eval, &text).unwrap();
    ok(&gaitlab(&d, &["tables", r]));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn unbounded_or_impossible_inputs_are_refused_quickly_by_name() {
    // Issue 31, items 6, 7 and 10, each under a 60 s deadline.
    let d = temp("inputs");
    let file = kq(&d, "eeppo");
    let f = file.to_str().unwrap();
    let quick = |args: &[&str]| refused(&gaitlab_in(&d, args, Duration::from_secs(60)));
    let original = std::fs::read_to_string(&file).unwrap();
    let with = |from: &str, to: &str| {
        std::fs::write(&file, original.replacen(from, to, 1)).unwrap();
        quick(&["experiment", f])
    };
    // YAML nesting hidden behind a '#' that is no comment, or in a block
    // scalar's quote.
    let deep = format!("algorithms: [eeppo#, {}", "[".repeat(200_000));
    let err = with("algorithms: [eeppo]", &deep);
    assert!(err.contains("nested more than 64"), "{err}");
    let err = with(
        "algorithms: [eeppo]",
        &format!("x: |\n  \"\nalgorithms: {}\ny: \"", "[".repeat(100)),
    );
    assert!(err.contains("nested more than 64"), "{err}");
    // Values that cannot be right.
    let err = with(
        "  sim:\n",
        "  sim:\n    motor: {kp: [.nan, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1]}\n",
    );
    assert!(err.contains("kp"), "{err}");
    let err = with(
        "  episode_steps: 100\n",
        "  episode_steps: 100\n  reward: {posture: 1e300}\n",
    );
    assert!(err.contains("reward.posture"), "{err}");
    let err = with(
        "    profile: metagym\n",
        "    profile: metagym\n    engine: {time_step: 1e30}\n",
    );
    assert!(err.contains("time_step"), "{err}");
    let err = with("eval_every: 512", "eval_every: 100000");
    assert!(err.contains("eval_every (100000)"), "{err}");
    let err = with("checkpoint_every: 512", "checkpoint_every: 1");
    assert!(err.contains("checkpoint_every must be >= 256"), "{err}");
    let err = with("name: kq", &format!("name: {}", "k".repeat(200_000)));
    assert!(
        err.len() < 2_000 && err.contains("at most 128 bytes"),
        "{} bytes",
        err.len()
    );
    let err = with("  num_steps: 64", "  num_steps: 64\n  learning_rate: 0");
    assert!(err.contains("(0, 1]") && err.len() < 400, "{err}");
    // A robot with a massless base or a negative box, and robot files,
    // URDFs and targets that never end.
    std::fs::write(&file, &original).unwrap();
    let urdf = d.join("kq_a1.urdf");
    let text = std::fs::read_to_string(&urdf).unwrap();
    std::fs::write(
        &urdf,
        text.replacen("<mass value=\"4.713\"", "<mass value=\"0\"", 1),
    )
    .unwrap();
    let err = quick(&["experiment", f]);
    assert!(err.contains("mass must be finite and > 0"), "{err}");
    let collision = text.find("<collision>").unwrap();
    let i = collision + text[collision..].find("<box size=\"").unwrap() + "<box size=\"".len();
    std::fs::write(&urdf, format!("{}-{}", &text[..i], &text[i..])).unwrap();
    let err = quick(&["experiment", f]);
    assert!(err.contains("sizes must be finite and > 0"), "{err}");
    std::fs::write(&urdf, &text).unwrap();
    let err = quick(&[
        "sim",
        "--scenario",
        "stand",
        "--steps",
        "2",
        "--urdf",
        "/dev/zero",
    ]);
    assert!(
        err.contains("/dev/zero") && err.contains("at most"),
        "{err}"
    );
    assert!(
        !err.contains("robot.yaml"),
        "a URDF's error blamed on the spec: {err}"
    );
    let err = quick(&["sim", "--targets", "/dev/zero"]);
    assert!(err.contains("at most"), "{err}");
    std::fs::write(d.join("zero.yaml"), "robot: /dev/zero\n").unwrap();
    let err = quick(&[
        "sim",
        "--scenario",
        "stand",
        "--steps",
        "2",
        "--settings",
        "zero.yaml",
    ]);
    assert!(err.contains("at most"), "{err}");
    let rows = "0,0,0,0,0,0,0,0,0,0,0,0\n".repeat(100_001);
    std::fs::write(d.join("long.csv"), rows).unwrap();
    let err = quick(&["sim", "--targets", "long.csv"]);
    assert!(err.contains("more than 100000 rows"), "{err}");
    // Counts that mean nothing, and a file given as an output directory.
    for (flag, v) in [
        ("--population", "0"),
        ("--iterations", "0"),
        ("--threads", "0"),
    ] {
        let err = quick(&["ftg", flag, v]);
        assert!(err.contains("must be at least 1"), "{flag}: {err}");
    }
    let err = quick(&["evaluate", "x", "--starts", "100000000"]);
    assert!(err.contains("1..=1000"), "{err}");
    std::fs::write(d.join("afile"), "").unwrap();
    let err = quick(&[
        "ftg",
        "--iterations",
        "1",
        "--population",
        "2",
        "--out",
        "afile",
    ]);
    assert!(err.contains("exists and is not a directory"), "{err}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn temporaries_of_a_failed_run_do_not_pile_up() {
    // Issue 31, item 9 (the full disk): a failed write leaves no temporary,
    // and an experiment's old temporaries are cleared on its next run.
    let d = temp("full");
    let file = kq(&d, "eeppo");
    let f = file.to_str().unwrap();
    let run = d.join("results/kq");
    std::fs::create_dir_all(run.join("tables")).unwrap();
    let stale = [
        run.join(".experiment.yaml.tmp999999_0"),
        run.join("tables/.table1.md.tmp999999_3"),
    ];
    let old = std::time::SystemTime::now() - Duration::from_secs(3600);
    for p in &stale {
        std::fs::write(p, "half").unwrap();
        std::fs::File::options()
            .write(true)
            .open(p)
            .unwrap()
            .set_modified(old)
            .unwrap();
    }
    ok(&gaitlab(&d, &["experiment", f]));
    for p in &stale {
        assert!(!p.exists(), "{} left", p.display());
    }
    // /dev/full: every write fails with ENOSPC.
    if Path::new("/dev/full").exists() {
        let out = d.join("out");
        std::fs::create_dir_all(&out).unwrap();
        let err = refused(&gaitlab(
            &d,
            &[
                "sim",
                "--scenario",
                "stand",
                "--steps",
                "2",
                "--out",
                "/dev/full",
            ],
        ));
        assert!(err.contains("No space left"), "{err}");
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn the_committed_results_pass_their_integrity_check() {
    // Every manifest, and every recorded setting and robot file, of
    // docs/results.
    let out = gaitlab(Path::new(ROOT), &["verify", "docs/results"]);
    let report = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{report}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(report.contains(" 0 inconsistent"), "{report}");
}

#[test]
fn a_damaged_experiment_file_is_refused_or_changes_nothing_already_computed() {
    // Issue 31's property: a finished experiment rerun from a damaged or
    // hand-edited copy of its file (40 byte-level damages, 20 line edits)
    // gives a clear error, or exits 0 with every finished job's record as
    // it was and the tree consistent (`gaitlab verify`); never a panic or a
    // hang (each run under a deadline).
    let d = temp("property");
    let file = kq(&d, "eeppo, sac");
    let f = file.to_str().unwrap();
    ok(&gaitlab(&d, &["experiment", f]));
    let original = std::fs::read(&file).unwrap();
    let records = |d: &Path| -> Vec<String> {
        ["eeppo", "sac"]
            .iter()
            .map(|a| {
                std::fs::read_to_string(d.join(format!("results/kq/{a}/seed0/final.json")))
                    .unwrap_or_default()
            })
            .collect()
    };
    let before = records(&d);
    let (mut refusals, mut runs) = (0, 0);
    let text = String::from_utf8(original.clone()).unwrap();
    let edits = line_edits(&text, 20, 32)
        .into_iter()
        .map(String::into_bytes);
    for (k, bytes) in mutations(&original, 40, 31)
        .into_iter()
        .chain(edits)
        .enumerate()
    {
        std::fs::write(&file, &bytes).unwrap();
        let out = gaitlab_in(&d, &["experiment", f], Duration::from_secs(120));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!err.contains("panicked"), "mutation {k}: a panic: {err}");
        if !out.status.success() {
            assert!(
                err.contains("error"),
                "mutation {k}: no error message: {err}"
            );
            refusals += 1;
            continue;
        }
        runs += 1;
        assert_eq!(
            records(&d),
            before,
            "mutation {k}: rc 0 and a finished job's record changed"
        );
        let verify = gaitlab(&d, &["verify", d.join("results").to_str().unwrap()]);
        assert!(
            verify.status.success(),
            "mutation {k}: rc 0 and the tree inconsistent: {}",
            String::from_utf8_lossy(&verify.stdout)
        );
    }
    // Both outcomes occur (else the property tested nothing).
    assert!(refusals > 0 && runs > 0, "{refusals} refused, {runs} ran");
    let _ = std::fs::remove_dir_all(&d);
}
