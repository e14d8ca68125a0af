//! The Markdown page's sections after the comparisons: the curve figures,
//! and each ES arm's phases against another run's fixed FTG.

use std::path::{Path, PathBuf};

use super::protocol::same_protocol;
use super::row::label;
use super::scores::arm_jobs;
use super::{Curves, PhasesComparison, Side};
use crate::experiment::error::{ExperimentError, Result};
use crate::results::job_results::JobResults;

/// The curve figures (their SVG paths go to `written`, each with its PNG
/// beside it), and the Markdown section that shows them.
pub(super) fn curves(list: &[Curves], out: &Path, written: &mut Vec<PathBuf>) -> Result<String> {
    let fdir = crate::io::parent_of(out).join("figures");
    let mut md = String::from("\n## Held-out success over training\n\n");
    for c in list {
        for l in &c.lines[1..] {
            same_protocol(&c.lines[0].run, &l.run)?;
        }
        let loaded: Vec<(String, Vec<JobResults>)> = c
            .lines
            .iter()
            .map(|l| {
                let side = Side {
                    run: l.run.clone(),
                    arm: l.arm.clone(),
                };
                Ok((l.label.clone(), arm_jobs(&side)?))
            })
            .collect::<Result<_>>()?;
        let groups: Vec<(String, Vec<&JobResults>)> = loaded
            .iter()
            .map(|(label, jobs)| (label.clone(), jobs.iter().collect()))
            .collect();
        let stem = fdir.join(&c.name);
        let Some(svg) = crate::results::figures::held_out_curves(&groups, &c.title, &stem)? else {
            return Err(ExperimentError::Invalid(format!(
                "curves: '{}': a line's runs have no held-out success in their eval.csv \
                 (records older than the held-out protocol)",
                c.name
            )));
        };
        written.push(svg);
        let shown: Vec<String> = c
            .lines
            .iter()
            .map(|l| format!("{}: `{}` of `{}`", l.label, l.arm, l.run.display()))
            .collect();
        md.push_str(&format!(
            "![{title}](figures/{name}.png)\n\n*{title}: the share of each seed's held-out starts \
             that succeed, mean over seeds with its bootstrap band, against learner steps \
             (eval.csv's `held_out_success_rate`); {shown}.*\n\n",
            title = c.title,
            name = c.name,
            shown = shown.join("; ")
        ));
    }
    Ok(md)
}

/// The phases section of the Markdown page, and its CSV (a line per seed).
pub(super) fn phases(list: &[PhasesComparison]) -> Result<(String, String)> {
    use crate::results::es_phases;
    let mut md = format!(
        "\n## Each ES phase against a fixed FTG of another run\n\n\
         As `tables/es_phases.md` within a run (the PPO stretch after each ES phase, the \
         held-out mean episode length's change, against the fixed-FTG seed's over the same \
         learner steps), here across runs, paired by seed. {}",
        es_phases::MOVED_TEXT
    );
    let mut csv = String::from(es_phases::CSV_HEADER);
    for c in list {
        same_protocol(&c.es.run, &c.fixed.run)?;
        let (es_dir, fixed_dir) = (c.es.run.join(&c.es.arm), c.fixed.run.join(&c.fixed.arm));
        let seeds = es_phases::seeds_of(&es_dir, &fixed_dir)?;
        if seeds.is_empty() {
            return Err(ExperimentError::Invalid(format!(
                "{} against {}: no seed finished in both with an ES phase and a stretch after it",
                es_dir.display(),
                fixed_dir.display()
            )));
        }
        let (a, b) = (label(&c.es), label(&c.fixed));
        csv.push_str(&es_phases::csv_lines(
            &es_dir.display().to_string(),
            &fixed_dir.display().to_string(),
            &seeds,
        ));
        md.push_str(&format!(
            "### {}\n\n{}{}\n{}{}\n",
            c.question,
            es_phases::ALL_HEADER,
            es_phases::all_row(&a, &b, &seeds),
            es_phases::MOVED_HEADER,
            es_phases::moved_row(&a, &b, &seeds)
        ));
    }
    Ok((md, csv))
}
