//! `gaitlab tables DIR`: the paper's tables and figures, from stored results
//! alone (whatever jobs exist), as Markdown, CSV, SVG and PNG, and
//! `gaitlab sensitivity`'s tables from its records. Running it twice gives
//! identical files.

use crate::experiment::error::{ExperimentError, Result};
use std::path::{Path, PathBuf};

use super::job_results::by_arm;
pub use super::job_results::{
    load, nominal_success, steps_to_convergence, success, trots, EpisodeRow, EvalRow, JobResults,
    TrajectoryRow, FEET,
};
use crate::experiment::job_dir::FINAL;
use crate::io::write_atomic;

/// Writes tables and figures; returns the files written.
pub fn write_all(dir: &Path) -> Result<Vec<PathBuf>> {
    write_to(dir, dir)
}

/// Writes the tables and figures of the run directory `dir` under `out`
/// (`out/tables`, `out/figures`); returns the files written. `out = dir`
/// is `write_all`; another `out` leaves `dir` as it is (the check that
/// committed tables regenerate to their bytes).
pub fn write_to(dir: &Path, out: &Path) -> Result<Vec<PathBuf>> {
    if dir.join(FINAL).is_file() || dir.join(crate::experiment::job_dir::CHECKPOINT).is_dir() {
        let run_dir = dir
            .parent()
            .and_then(Path::parent)
            .unwrap_or(Path::new(".."));
        return Err(ExperimentError::Invalid(format!(
            "{}: a job directory (RUN_DIR/ALG/seedK); tables are written for a whole \
             experiment: give its run directory, {}",
            dir.display(),
            run_dir.display()
        )));
    }
    let jobs = load(dir)?;
    if jobs.is_empty() {
        return Err(ExperimentError::Invalid(format!(
            "{}: no finished jobs (final.json) yet, or not an experiment's run directory \
             (RUN_DIR, holding ALG/seedK job directories)",
            dir.display()
        )));
    }
    let tdir = out.join("tables");
    let mut written = Vec::new();
    let mut put = |path: PathBuf, text: String| -> Result<()> {
        write_atomic(&path, text.as_bytes()).map_err(|e| ExperimentError::at(&path, e))?;
        written.push(path);
        Ok(())
    };
    let by_alg = by_arm(&jobs);
    for (name, (md, csv)) in [
        ("table1", super::table1::tables(&jobs)),
        ("comparison", super::comparison::tables(&by_alg)),
        (
            "heldout",
            super::heldout::tables(&super::arms::ArmSummary::all(&by_alg)),
        ),
        (
            "steadiness",
            super::steadiness::tables(&by_alg, super::steadiness::Outcome::Walk),
        ),
        (
            "steadiness_trot",
            super::steadiness::tables(&by_alg, super::steadiness::Outcome::Trot),
        ),
        ("compute", super::compute::tables(&by_alg)),
        ("rates", super::rates::tables(&by_alg)),
    ] {
        put(tdir.join(format!("{name}.md")), md)?;
        put(tdir.join(format!("{name}.csv")), csv)?;
    }
    if let Some((md, csv)) = crate::results::es_phases::tables(dir)? {
        put(tdir.join("es_phases.md"), md)?;
        put(tdir.join("es_phases.csv"), csv)?;
    }
    if let Some((md, csv)) = crate::results::refits::tables(dir)? {
        put(tdir.join("critic_refit.md"), md)?;
        put(tdir.join("critic_refit.csv"), csv)?;
    }
    written.extend(super::figures::write(&by_alg, &out.join("figures"))?);
    // `gaitlab sensitivity`'s tables, remade from its records and the
    // sensitivity file it kept beside them.
    let sensitivity = dir.join(SENSITIVITY);
    if let Some(cfg) = super::sensitivity::recorded(&sensitivity)? {
        written.extend(super::sensitivity::write_tables_to(
            &cfg,
            &sensitivity,
            &out.join(SENSITIVITY),
        )?);
    }
    Ok(written)
}

/// `gaitlab sensitivity`'s default output directory under a run directory.
pub const SENSITIVITY: &str = "sensitivity";
