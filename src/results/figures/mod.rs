//! The figures of `gaitlab tables`: fig. 3-8 and the held-out curves over
//! training, as SVG with a PNG beside each.

mod curve;
mod final_policy;
mod rliable;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::experiment::error::{ExperimentError, Result};
use crate::plot::{save_panels, Band, Line, Panel};
use crate::results::job_results::JobResults;
use curve::{band_note, band_note_of, curve, EvalColumn};
use final_policy::final_policy_figures;
use rliable::{interval_estimates, performance_profile};

/// The figures (fig. 3-8 and the held-out success curves) into `fdir`;
/// returns the SVGs written (each has its PNG beside it).
pub fn write(by_alg: &BTreeMap<usize, Vec<&JobResults>>, fdir: &Path) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(fdir).map_err(|e| ExperimentError::at(fdir, e))?;
    let mut written = learning_curves(by_alg, fdir)?;
    // A footfall diagram per job that recorded its footfalls.
    for j in by_alg.values().flatten() {
        if let Some(files) =
            crate::results::footfalls::job_diagram(&j.dir, &j.algorithm, j.seed, fdir)?
        {
            written.extend(files.into_iter().take(1));
        }
    }
    written.extend(final_policy_figures(by_alg, fdir)?);
    Ok(written)
}

/// Fig. 3 and the held-out curves over training (success, its
/// performance profile and interval estimates, trot success).
fn learning_curves(
    by_alg: &BTreeMap<usize, Vec<&JobResults>>,
    fdir: &Path,
) -> Result<Vec<PathBuf>> {
    let mut written = Vec::new();
    let panel = |title: &str, x_label: &str, y_label: &str, value: EvalColumn, x: EvalColumn| {
        let (lines, bands): (Vec<Line>, Vec<Option<Band>>) =
            by_alg.values().filter_map(|g| curve(g, value, x)).unzip();
        let mut p = Panel::lines(title, x_label, y_label, lines);
        p.bands = bands;
        p.band_note = band_note(by_alg).map(String::from);
        p
    };
    let fig3 = panel(
        "Fig. 3: nominal-start return against learner steps",
        "learner steps",
        "episode return",
        |r| Some(r.ret),
        |r| Some(r.learner_steps),
    );
    let fig3_total = panel(
        "Fig. 3 against all environment steps",
        "environment steps, ES included",
        "episode return",
        |r| Some(r.ret),
        |r| r.total_env_steps,
    );
    let panels: Vec<Panel> = if by_alg.values().all(|g| {
        g.iter()
            .all(|j| j.eval.first().is_some_and(|r| r.total_env_steps.is_some()))
    }) {
        vec![fig3, fig3_total]
    } else {
        vec![fig3]
    };
    let columns = panels.len();
    save_panels(&fdir.join("fig3_reward"), &panels, columns)?;
    written.push(fdir.join("fig3_reward.svg"));
    written.extend(held_out_figures(by_alg, fdir, &panel)?);
    Ok(written)
}

/// The held-out figures: success and trot success over learner steps and
/// over all environment steps, rliable's performance profile and interval
/// estimates; `panel` draws one curve per arm.
fn held_out_figures(
    by_alg: &BTreeMap<usize, Vec<&JobResults>>,
    fdir: &Path,
    panel: &dyn Fn(&str, &str, &str, EvalColumn, EvalColumn) -> Panel,
) -> Result<Vec<PathBuf>> {
    let mut written = Vec::new();
    // A held-out column against learner steps and against every
    // environment step, the ES's included.
    let over_steps = |what: &str, y_label: &str, value: EvalColumn| {
        vec![
            panel(
                &format!("{what} against learner steps"),
                "learner steps",
                y_label,
                value,
                |r| Some(r.learner_steps),
            ),
            panel(
                &format!("{what} against all environment steps"),
                "environment steps, ES included",
                y_label,
                value,
                |r| r.total_env_steps,
            ),
        ]
    };
    let success_panels = over_steps("held-out success", "success probability", |r| {
        r.held_out_success_rate
    });
    if success_panels.iter().all(|p| !p.lines.is_empty()) {
        save_panels(&fdir.join("held_out_success"), &success_panels, 2)?;
        written.push(fdir.join("held_out_success.svg"));
    }
    // rliable's performance profile of the held-out success: per arm, the
    // share of seeds whose success probability is at least tau.
    if let Some(panel) = performance_profile(by_alg) {
        save_panels(&fdir.join("performance_profile"), &[panel], 1)?;
        written.push(fdir.join("performance_profile.svg"));
    }
    // rliable's interval estimates: the IQM and the mean of the final
    // held-out success per arm, each with its bootstrap interval.
    if let Some(panels) = interval_estimates(by_alg) {
        save_panels(&fdir.join("interval_estimates"), &panels, 2)?;
        written.push(fdir.join("interval_estimates.svg"));
    }
    // Trot success, for runs whose evaluations classified gaits (every
    // arm's, or none is drawn).
    let trot_panels = over_steps("held-out trot success", "trot success probability", |r| {
        r.held_out_trot_success_rate
    });
    if trot_panels.iter().all(|p| p.lines.len() == by_alg.len()) {
        save_panels(&fdir.join("held_out_trot_success"), &trot_panels, 2)?;
        written.push(fdir.join("held_out_trot_success.svg"));
    }
    Ok(written)
}

/// Held-out success against learner steps, a line per group of seeds
/// (its label, and the seeds' records: one arm of one run), with its
/// bootstrap band: `stem.svg` and `stem.png`. None when some group has no
/// held-out success in its eval.csv (records older than the protocol).
pub fn held_out_curves(
    groups: &[(String, Vec<&JobResults>)],
    title: &str,
    stem: &Path,
) -> Result<Option<PathBuf>> {
    let mut lines = Vec::new();
    let mut bands = Vec::new();
    for (label, jobs) in groups {
        let Some((mut line, band)) =
            curve(jobs, |r| r.held_out_success_rate, |r| Some(r.learner_steps))
        else {
            return Ok(None);
        };
        line.label = match jobs.len() {
            1 => format!("{label} (1 seed)"),
            n => format!("{label} ({n} seeds)"),
        };
        lines.push(line);
        bands.push(band);
    }
    let mut panel = Panel::lines(title, "learner steps", "success probability", lines);
    panel.bands = bands;
    panel.band_note =
        band_note_of(&groups.iter().map(|(_, j)| j.len()).collect::<Vec<_>>()).map(String::from);
    save_panels(stem, &[panel], 1).map_err(|e| ExperimentError::at(stem, e))?;
    Ok(Some(stem.with_extension("svg")))
}
