//! The committed tables and figures (the sensitivity tables among them)
//! are what `gaitlab tables` and `gaitlab compare` make of the committed
//! records: regenerated into a
//! scratch directory, every file is byte-identical to its committed copy
//! (issue 26: "`gaitlab tables` over every results directory leaves `git
//! status` clean").

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Visits `dir` and, in name order, the directories under it; `visit`
/// says whether to go below the one it is given.
fn walk(dir: &Path, visit: &mut impl FnMut(&Path) -> bool) {
    if !visit(dir) {
        return;
    }
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_dir())
        .collect();
    entries.sort();
    for e in entries {
        walk(&e, visit);
    }
}

/// Every run directory under docs/results: an experiment.yaml beside its
/// tables.
fn run_dirs(dir: &Path, out: &mut Vec<PathBuf>) {
    walk(dir, &mut |d| {
        let run = d.join("experiment.yaml").is_file() && d.join("tables").is_dir();
        if run {
            out.push(d.to_path_buf());
        }
        !run
    });
}

/// The files written, with the PNG beside each SVG (the writers name the
/// SVG only).
fn with_pngs(mut written: Vec<PathBuf>) -> Vec<PathBuf> {
    let pngs: Vec<PathBuf> = written
        .iter()
        .filter(|w| w.extension().is_some_and(|e| e == "svg"))
        .map(|w| w.with_extension("png"))
        .collect();
    written.extend(pngs);
    written
}

/// The files written under `scratch` that differ from their copies under
/// `committed` (or have none), by path relative to both.
fn differing(written: &[PathBuf], scratch: &Path, committed: &Path) -> Vec<String> {
    written
        .iter()
        .filter_map(|w| {
            let rel = w.strip_prefix(scratch).unwrap();
            let theirs = std::fs::read(committed.join(rel)).ok();
            (theirs.as_deref() != Some(&std::fs::read(w).unwrap()[..]))
                .then(|| committed.join(rel).display().to_string())
        })
        .collect()
}

#[test]
fn every_committed_table_and_figure_regenerates_to_its_committed_bytes() {
    let mut runs = Vec::new();
    run_dirs(&root().join("docs/results"), &mut runs);
    assert!(
        runs.len() >= 10,
        "found only {} run directories",
        runs.len()
    );
    let scratch = std::env::temp_dir().join(format!("gaitlab-committed-{}", std::process::id()));
    let mut stale = Vec::new();
    for (k, run) in runs.iter().enumerate() {
        let out = scratch.join(k.to_string());
        let written = with_pngs(
            gaitlab::results::tables::write_to(run, &out)
                .unwrap_or_else(|e| panic!("{}: {e}", run.display())),
        );
        stale.extend(differing(&written, &out, run));
    }
    let _ = std::fs::remove_dir_all(&scratch);
    assert!(
        stale.is_empty(),
        "committed files that `gaitlab tables` would change (regenerate them and commit): {stale:#?}"
    );
}

#[test]
fn the_committed_verdicts_regenerate_to_their_committed_bytes() {
    let root = root();
    let mut file =
        gaitlab::results::verdicts::read(&root.join("experiments/claims/verdicts.yaml")).unwrap();
    // The runs are named relative to the project directory, where cargo
    // runs the tests.
    let committed = root.join(&file.out).parent().unwrap().to_path_buf();
    let scratch = std::env::temp_dir().join(format!("gaitlab-verdicts-{}", std::process::id()));
    file.out = scratch.join("verdicts");
    let written = with_pngs(gaitlab::results::verdicts::write(&file).unwrap());
    let stale = differing(&written, &scratch, &committed);
    let _ = std::fs::remove_dir_all(&scratch);
    assert!(
        stale.is_empty(),
        "verdicts that `gaitlab compare experiments/claims/verdicts.yaml` would change: {stale:?}"
    );
}

/// Every job directory under `dir` with a footfall record.
fn footfall_jobs(dir: &Path, out: &mut Vec<PathBuf>) {
    walk(dir, &mut |d| {
        if d.join("final_footfalls.csv").is_file() {
            out.push(d.to_path_buf());
        }
        true
    });
}

/// A footfall diagram's caption joins two records, the contacts it draws
/// (final_footfalls.csv) and the gait of held-out start 0
/// (final_episodes.csv, row 0): they are one episode, so the contacts'
/// rhythm gives that row's label and frequency.
#[test]
fn each_committed_footfall_record_is_the_episode_its_caption_names() {
    use gaitlab::results::footfalls::{first_episode_gait, Footfalls};
    let mut jobs = Vec::new();
    footfall_jobs(&root().join("docs/results"), &mut jobs);
    assert!(jobs.len() > 100, "{} footfall records", jobs.len());
    let mut checked = 0;
    for job in &jobs {
        let Some((gait, hz, _)) = first_episode_gait(&job.join("final_episodes.csv")) else {
            continue;
        };
        let f = Footfalls::read(&job.join("final_footfalls.csv")).unwrap();
        let dt = f.t[1] - f.t[0];
        let Some(r) = gaitlab::gait::episode_rhythm(&f.contacts, dt) else {
            assert!(
                gait.is_empty() || gait == "none",
                "{}: too short for a gait, labelled {gait}",
                job.display()
            );
            continue;
        };
        let label = gaitlab::gait::Gait::of(&r).name();
        assert_eq!(label, gait, "{}", job.display());
        if let Ok(hz) = hz.parse::<f64>() {
            assert!(
                (r.frequency - hz).abs() < 1e-3,
                "{}: {} against {hz}",
                job.display(),
                r.frequency
            );
        }
        checked += 1;
    }
    assert!(checked > 100, "{checked} of {} checked", jobs.len());
}
