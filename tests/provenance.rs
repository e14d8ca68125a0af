//! The claims blocks' job queue (`docs/results/claims/provenance/queue.sh`)
//! keeps an honest log: every line of its queue file is run, comments and
//! blank lines are not, and each job's end carries that job's exit code.

mod common;

use std::path::Path;
use std::process::Command;

#[test]
fn the_queue_runs_every_job_and_logs_each_ones_own_exit_code() {
    // The script finds the project two levels above docs/results/claims/,
    // so it runs from a copy in a scratch tree of the same shape.
    let d = common::scratch("provenance", "queue");
    let here = d.join("docs/results/claims/provenance");
    std::fs::create_dir_all(&here).unwrap();
    let script = here.join("queue.sh");
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/results/claims/provenance/queue.sh"),
        &script,
    )
    .unwrap();
    // A stand-in for the frozen binary (named as the queue counts them):
    // a job under fail/ exits 3, the others print what they were asked.
    let bin = d.join("gaitlab-0123abc");
    std::fs::write(
        &bin,
        "#!/bin/sh\ncase \"$4\" in fail/*) echo failed >&2; exit 3;; esac\necho \"ran $2 $4 $5 $6\"\n",
    )
    .unwrap();
    Command::new("chmod").arg("+x").arg(&bin).status().unwrap();
    let queue = here.join("queue-t.txt");
    std::fs::write(
        &queue,
        "# a comment\nexperiments/a.yaml ok/seed1\n\nexperiments/a.yaml fail/seed2\n  # indented\nexperiments/b.yaml ok/seed3\n",
    )
    .unwrap();
    // Slots far above what runs here, so that jobs of other queues on the
    // machine do not hold this one up.
    common::stdout_of(
        Command::new("bash")
            .arg(&script)
            .arg(&bin)
            .arg(&queue)
            .arg("64"),
    );
    let log = std::fs::read_to_string(here.join("jobs.log")).unwrap();
    let lines: Vec<&str> = log.lines().collect();
    assert_eq!(lines.len(), 6, "{log}");
    for (job, rc) in [
        ("experiments/a.yaml ok/seed1", 0),
        ("experiments/a.yaml fail/seed2", 3),
        ("experiments/b.yaml ok/seed3", 0),
    ] {
        assert!(
            lines
                .iter()
                .any(|l| l.ends_with(&format!(" start {job} (gaitlab-0123abc)"))),
            "{log}"
        );
        assert!(
            lines
                .iter()
                .any(|l| l.ends_with(&format!(" end rc={rc} {job}"))),
            "{job}: {log}"
        );
    }
    // Each job's output goes to its own log under the project's results/,
    // one thread each.
    let job_log =
        std::fs::read_to_string(d.join("results/queue-experiments_a.yaml-ok_seed1.log")).unwrap();
    assert_eq!(job_log, "ran experiments/a.yaml ok/seed1 --threads 1\n");
    let failed =
        std::fs::read_to_string(d.join("results/queue-experiments_a.yaml-fail_seed2.log")).unwrap();
    assert_eq!(failed, "failed\n");
    let _ = std::fs::remove_dir_all(&d);
}
