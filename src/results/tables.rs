//! `gaitlab tables DIR`: the paper's tables and figures, from stored results
//! alone (whatever jobs exist), as Markdown, CSV, SVG and PNG. Running it
//! twice gives identical files.

use crate::experiment::error::{ExperimentError, Result};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::cells::{f, interval, mean_std, paper, SMALL_N};
use super::job_results::{has_held_out, order};
pub use super::job_results::{
    load, nominal_success, steps_to_convergence, success, trots, EpisodeRow, EvalRow, JobResults,
    TrajectoryRow, FEET,
};
use super::stats;
use crate::experiment::job_dir::FINAL;
use crate::io::write_atomic;
use crate::plot::{save_panels, Band, Line, Panel};

/// The held-out results per arm and the tests between arms (Markdown, CSV).
/// An eval.csv column, when the row has it.
type EvalColumn = fn(&EvalRow) -> Option<f64>;

/// Mean over seeds with a bootstrap 95 % band (none for one seed), at the
/// evaluations all seeds of the group have, of `value` against `x`; None
/// unless every one of those rows has both.
fn curve(group: &[&JobResults], value: EvalColumn, x: EvalColumn) -> Option<(Line, Option<Band>)> {
    let n = group.iter().map(|j| j.eval.len()).min().unwrap_or(0);
    let has = |j: &&JobResults| {
        j.eval[..n]
            .iter()
            .all(|r| value(r).is_some() && x(r).is_some())
    };
    if n == 0 || !group.iter().all(has) {
        return None;
    }
    let at = |j: &&JobResults, k: usize, column: EvalColumn| column(&j.eval[k]).unwrap_or(f64::NAN);
    let pts: Vec<(f64, f64, f64, f64)> = (0..n)
        .map(|k| {
            let v: Vec<f64> = group.iter().map(|j| at(j, k, value)).collect();
            let x = stats::mean(&group.iter().map(|j| at(j, k, x)).collect::<Vec<_>>());
            let (lo, hi) = interval(&v, stats::mean);
            (x, stats::mean(&v), lo, hi)
        })
        .collect();
    let seeds = match group.len() {
        1 => "1 seed".to_string(),
        n => format!("{n} seeds"),
    };
    Some((
        Line {
            label: format!("{} ({seeds})", group[0].algorithm),
            points: pts.iter().map(|p| (p.0, p.1)).collect(),
        },
        (group.len() > 1).then(|| Band {
            points: pts.iter().map(|p| (p.0, p.2, p.3)).collect(),
        }),
    ))
}

/// The performance profile (Agarwal et al. 2021, rliable) of the final
/// held-out success probability: for tau from 0 to 1, the share of an
/// arm's seeds at or above tau, with a bootstrap band over seeds; None
/// when no arm has a held-out evaluation.
fn performance_profile(by_alg: &BTreeMap<usize, Vec<&JobResults>>) -> Option<Panel> {
    let taus: Vec<f64> = (0..=20).map(|k| k as f64 / 20.0).collect();
    let mut lines = Vec::new();
    let mut bands = Vec::new();
    for g in by_alg.values() {
        let scores: Vec<f64> = g
            .iter()
            .filter(|j| has_held_out(j))
            .map(|j| j.record.held_out.success_rate)
            .collect();
        if scores.is_empty() {
            continue;
        }
        let at = |tau: f64| -> Vec<f64> {
            scores
                .iter()
                .map(|&s| if s >= tau { 1.0 } else { 0.0 })
                .collect()
        };
        let n = scores.len();
        lines.push(Line {
            label: format!(
                "{} ({n} seed{})",
                g[0].algorithm,
                if n == 1 { "" } else { "s" }
            ),
            points: taus.iter().map(|&t| (t, stats::mean(&at(t)))).collect(),
        });
        bands.push((n > 1).then(|| {
            Band {
                points: taus
                    .iter()
                    .map(|&t| {
                        let (lo, hi) = interval(&at(t), stats::mean);
                        (t, lo, hi)
                    })
                    .collect(),
            }
        }));
    }
    if lines.is_empty() {
        return None;
    }
    let few = by_alg.values().any(|g| (2..SMALL_N).contains(&g.len()));
    let band = if few {
        "band: bootstrap; under 5 seeds, a range"
    } else {
        "band: 95 % bootstrap over seeds"
    };
    let mut panel = Panel::lines(
        "Performance profile: held-out success",
        &format!("tau, held-out success probability ({band})"),
        "share of seeds >= tau",
        lines,
    );
    panel.bands = bands;
    Some(panel)
}

/// The IQM and the mean of each arm's final held-out success probability
/// over seeds (Agarwal et al. 2021's interval estimates): per arm, at x =
/// its rank, a tick at the estimate and a bar over its bootstrap interval
/// (none for one seed); None when no arm has a held-out evaluation.
fn interval_estimates(by_alg: &BTreeMap<usize, Vec<&JobResults>>) -> Option<Vec<Panel>> {
    let arms: Vec<(&str, Vec<f64>)> = by_alg
        .values()
        .map(|g| {
            let scores: Vec<f64> = g
                .iter()
                .filter(|j| has_held_out(j))
                .map(|j| j.record.held_out.success_rate)
                .collect();
            (g[0].algorithm.as_str(), scores)
        })
        .filter(|(_, s)| !s.is_empty())
        .collect();
    if arms.is_empty() {
        return None;
    }
    let few = arms.iter().any(|(_, s)| (2..SMALL_N).contains(&s.len()));
    let band = if few {
        "bars: bootstrap; under 5 seeds, a range"
    } else {
        "bars: 95 % bootstrap over seeds"
    };
    let panel = |name: &str, stat: fn(&[f64]) -> f64| {
        let lines = arms
            .iter()
            .enumerate()
            .map(|(k, (arm, scores))| {
                let x = k as f64;
                let est = stat(scores);
                let (lo, hi) = if scores.len() > 1 {
                    interval(scores, stat)
                } else {
                    (est, est)
                };
                Line {
                    label: format!(
                        "{arm} ({} seed{})",
                        scores.len(),
                        if scores.len() == 1 { "" } else { "s" }
                    ),
                    points: vec![(x - 0.25, est), (x + 0.25, est), (x, est), (x, lo), (x, hi)],
                }
            })
            .collect();
        Panel::lines(
            &format!("{name} of the final held-out success"),
            &format!("arm, in the legend's order ({band})"),
            "success probability",
            lines,
        )
    };
    Some(vec![panel("IQM", stats::iqm), panel("Mean", stats::mean)])
}

/// What a curve figure's title says of its band: a 95 % bootstrap band
/// over seeds, and which arms have none (one seed).
fn band_note(by_alg: &BTreeMap<usize, Vec<&JobResults>>) -> &'static str {
    let few = by_alg.values().any(|g| (2..SMALL_N).contains(&g.len()));
    if by_alg.values().all(|g| g.len() == 1) {
        "one seed: no band"
    } else if by_alg.values().all(|g| g.len() > 1) {
        if few {
            "mean, bootstrap band over seeds (under 5 seeds: a range, not 95 %)"
        } else {
            "mean, 95 % bootstrap band over seeds"
        }
    } else if few {
        "mean, bootstrap band (under 5 seeds: a range, not 95 %); none for one-seed arms"
    } else {
        "mean, 95 % bootstrap band; none for one-seed arms"
    }
}

/// Writes tables and figures; returns the files written.
pub fn write_all(dir: &Path) -> Result<Vec<PathBuf>> {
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
    let tdir = dir.join("tables");
    let mut written = Vec::new();
    let mut put = |path: PathBuf, text: String| -> Result<()> {
        write_atomic(&path, text.as_bytes()).map_err(|e| ExperimentError::at(&path, e))?;
        written.push(path);
        Ok(())
    };
    let mut by_alg: BTreeMap<usize, Vec<&JobResults>> = BTreeMap::new();
    for j in &jobs {
        by_alg.entry(order(&j.algorithm)).or_default().push(j);
    }
    for (name, (md, csv)) in [
        ("table1", table1(&jobs)),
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
        ("compute", compute(&by_alg)),
    ] {
        put(tdir.join(format!("{name}.md")), md)?;
        put(tdir.join(format!("{name}.csv")), csv)?;
    }
    if let Some((md, csv)) = crate::results::es_phases::tables(dir)? {
        put(tdir.join("es_phases.md"), md)?;
        put(tdir.join("es_phases.csv"), csv)?;
    }
    written.extend(figures(&by_alg, &dir.join("figures"))?);
    Ok(written)
}

/// (a) Table 1: roll and pitch of the final EEPPO policy (markdown, CSV).
fn table1(jobs: &[JobResults]) -> (String, String) {
    let eeppo: Vec<&JobResults> = jobs.iter().filter(|j| j.algorithm == "eeppo").collect();
    let steps = jobs.first().map_or(600, |j| j.episode_steps);
    let mut md = format!(
        "# Table 1: roll and pitch over a {steps}-step evaluation of the final EEPPO policy (rad)\n\n",
    );
    let mut csv = String::from("row,seed,std,mean,max,min\n");
    md.push_str("| | seed | std | mean | max | min |\n|---|---:|---:|---:|---:|---:|\n");
    for (name, key, paper) in [
        ("roll", "roll", paper::TABLE1_ROLL),
        ("pitch", "pitch", paper::TABLE1_PITCH),
    ] {
        let mut per_seed = Vec::new();
        for j in &eeppo {
            let e = &j.record.evaluation;
            let v = if key == "roll" {
                [e.roll_std, e.roll_mean, e.roll_max, e.roll_min]
            } else {
                [e.pitch_std, e.pitch_mean, e.pitch_max, e.pitch_min]
            };
            let _ = writeln!(
                md,
                "| {name} | {} | {} | {} | {} | {} |",
                j.seed,
                f(v[0]),
                f(v[1]),
                f(v[2]),
                f(v[3])
            );
            let _ = writeln!(
                csv,
                "{name},{},{:.6},{:.6},{:.6},{:.6}",
                j.seed, v[0], v[1], v[2], v[3]
            );
            per_seed.push(v);
        }
        if !per_seed.is_empty() {
            let m: Vec<f64> = (0..4)
                .map(|k| mean_std(&per_seed.iter().map(|v| v[k]).collect::<Vec<_>>()).0)
                .collect();
            let _ = writeln!(
                md,
                "| {name} | mean of seeds | {} | {} | {} | {} |",
                f(m[0]),
                f(m[1]),
                f(m[2]),
                f(m[3])
            );
            let _ = writeln!(
                csv,
                "{name},mean,{:.6},{:.6},{:.6},{:.6}",
                m[0], m[1], m[2], m[3]
            );
        }
        let _ = writeln!(
            md,
            "| {name} | paper | {} | {} | {} | {} |",
            f(paper[0]),
            f(paper[1]),
            f(paper[2]),
            f(paper[3])
        );
        let _ = writeln!(
            csv,
            "{name},paper,{},{},{},{}",
            paper[0], paper[1], paper[2], paper[3]
        );
    }
    if eeppo.is_empty() {
        md.push_str("\nNo finished EEPPO job yet.\n");
    }
    (md, csv)
}

/// The compute the finished jobs used: wall-clock time per arm from each
/// job's timing.csv (Markdown, CSV).
fn compute(by_alg: &BTreeMap<usize, Vec<&JobResults>>) -> (String, String) {
    let mut md = String::from(
        "# Compute used: wall-clock training time of the finished jobs\n\n\
         From each job's timing.csv (the seconds of each stretch of training up to its last \
         checkpoint, added up over the stretches; evaluations and ES phases included, work \
         redone after a kill not). Each job ran on the cores its run gave it (`--threads`), \
         beside whatever else the machine ran, so these are costs on that machine, not \
         benchmarks.\n\n\
         | algorithm | jobs | learner steps per job | ES steps per job, mean | hours, all jobs | minutes per job, median [min, max] |\n\
         |---|---:|---:|---:|---:|---|\n",
    );
    let mut csv = String::from(
        "algorithm,jobs,learner_steps,es_steps_mean,hours,minutes_median,minutes_min,minutes_max\n",
    );
    let mut total = 0.0;
    for group in by_alg.values() {
        let alg = &group[0].algorithm;
        let minutes: Vec<f64> = group
            .iter()
            .filter_map(|j| j.wall_seconds)
            .map(|s| s / 60.0)
            .collect();
        if minutes.is_empty() {
            continue;
        }
        let hours = minutes.iter().sum::<f64>() / 60.0;
        total += hours;
        let steps = stats::median(
            group
                .iter()
                .map(|j| j.record.learner_steps as f64)
                .collect(),
        );
        let es = stats::mean(
            &group
                .iter()
                .map(|j| j.record.es_steps as f64)
                .collect::<Vec<_>>(),
        );
        let (lo, hi) = minutes
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &m| {
                (a.min(m), b.max(m))
            });
        let med = stats::median(minutes.clone());
        let _ = writeln!(
            md,
            "| {alg} | {} | {steps:.0} | {es:.0} | {hours:.2} | {med:.1} [{lo:.1}, {hi:.1}] |",
            minutes.len()
        );
        let _ = writeln!(
            csv,
            "{alg},{},{steps:.0},{es:.0},{hours:.4},{med:.2},{lo:.2},{hi:.2}",
            minutes.len()
        );
    }
    let _ = writeln!(md, "\nAll arms: {total:.1} hours.");
    (md, csv)
}

/// The figures (fig. 3-8 and the held-out success curves) into `fdir`;
/// returns the SVGs written (each has its PNG beside it).
fn figures(by_alg: &BTreeMap<usize, Vec<&JobResults>>, fdir: &Path) -> Result<Vec<PathBuf>> {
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
        p
    };
    let fig3 = panel(
        &format!("Fig. 3: nominal-start return ({})", band_note(by_alg)),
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
                &format!("{what} ({})", band_note(by_alg)),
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

/// A final-policy time series: panel title, y label, value.
type Series = (&'static str, &'static str, fn(&TrajectoryRow) -> f64);

/// Figs. 4, 6 and 7 over time: file, columns, panels.
const TIME_FIGURES: [(&str, usize, &[Series]); 3] = [
    (
        "fig4_x_displacement",
        1,
        &[(
            "Fig. 4: base x displacement, final policy (each arm's first seed)",
            "x (m)",
            |r| r.x,
        )],
    ),
    (
        "fig6_roll_pitch",
        2,
        &[
            (
                "Fig. 6: roll, final policy (each arm's first seed)",
                "roll (rad)",
                |r| r.roll,
            ),
            (
                "Fig. 6: pitch, final policy (each arm's first seed)",
                "pitch (rad)",
                |r| r.pitch,
            ),
        ],
    ),
    (
        "fig7_rates",
        2,
        &[
            ("Fig. 7: roll rate (each arm's first seed)", "rad/s", |r| {
                r.roll_rate
            }),
            ("Fig. 7: pitch rate (each arm's first seed)", "rad/s", |r| {
                r.pitch_rate
            }),
        ],
    ),
];

/// Figs. 4, 6, 7 and 8: the final policy of each arm's first seed.
fn final_policy_figures(
    by_alg: &BTreeMap<usize, Vec<&JobResults>>,
    fdir: &Path,
) -> Result<Vec<PathBuf>> {
    let mut written = Vec::new();
    // Final-policy trajectories: the first seed of each algorithm.
    let firsts: Vec<&JobResults> = by_alg.values().map(|g| g[0]).collect();
    let series = |value: fn(&TrajectoryRow) -> f64| -> Vec<Line> {
        firsts
            .iter()
            .map(|j| Line {
                label: format!("{} seed {}", j.algorithm, j.seed),
                points: j.trajectory.iter().map(|r| (r.t, value(r))).collect(),
            })
            .collect()
    };
    for (stem, columns, panels) in TIME_FIGURES {
        let panels: Vec<Panel> = panels
            .iter()
            .map(|(title, y, value)| Panel::lines(title, "time (s)", y, series(*value)))
            .collect();
        save_panels(&fdir.join(stem), &panels, columns)?;
    }
    let feet: Vec<Panel> = FEET
        .iter()
        .enumerate()
        .map(|(foot, leg)| {
            Panel::lines(
                &format!("Fig. 8: {leg} foot, body xOz plane (each arm's first seed)"),
                "x (m)",
                "z (m)",
                firsts
                    .iter()
                    .map(|j| Line {
                        label: format!("{} seed {}", j.algorithm, j.seed),
                        points: j.trajectory.iter().map(|r| r.feet[foot]).collect(),
                    })
                    .collect(),
            )
        })
        .collect();
    save_panels(&fdir.join("fig8_foot_trajectories"), &feet, 2)?;
    for stem in [
        "fig4_x_displacement",
        "fig6_roll_pitch",
        "fig7_rates",
        "fig8_foot_trajectories",
    ] {
        written.push(fdir.join(format!("{stem}.svg")));
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::evaluation::HeldOutSummary;
    use crate::experiment::job_dir::FinalRecord;
    use crate::results::job_results::wall_seconds;

    /// A job whose held-out episodes have these (success, roll std) pairs;
    /// the other angles are fixed multiples of the roll std.
    fn job(algorithm: &str, seed: u64, episodes: &[(bool, f64)]) -> JobResults {
        let succeeded = episodes.iter().filter(|e| e.0).count();
        JobResults {
            dir: PathBuf::new(),
            algorithm: algorithm.into(),
            seed,
            record: FinalRecord {
                algorithm: algorithm.into(),
                seed,
                learner_steps: 0,
                es_steps: 0,
                es_steps_reused: 0,
                held_out: HeldOutSummary {
                    episodes: episodes.len(),
                    success_rate: succeeded as f64 / episodes.len() as f64,
                    ..HeldOutSummary::default()
                },
                evaluation: Default::default(),
                provenance: None,
            },
            eval: Vec::new(),
            trajectory: Vec::new(),
            episodes: episodes
                .iter()
                .map(|&(success, r)| EpisodeRow {
                    success,
                    trot_success: None,
                    roll_std: r,
                    roll_max: 3.0 * r,
                    pitch_std: 0.5 * r,
                    pitch_max: 2.0 * r,
                })
                .collect(),
            wall_seconds: Some(60.0 * seed as f64),
            episode_steps: 600,
            min_speed: 0.5,
        }
    }

    #[test]
    fn the_performance_profile_is_the_share_of_seeds_at_or_above_each_tau() {
        // Seeds at held-out success 1/3, 2/3 and 1 (3 starts each).
        let jobs = [
            job("eeppo", 1, &[(true, 0.1), (false, 0.1), (false, 0.1)]),
            job("eeppo", 2, &[(true, 0.1), (true, 0.1), (false, 0.1)]),
            job("eeppo", 3, &[(true, 0.1), (true, 0.1), (true, 0.1)]),
        ];
        let mut by_alg: BTreeMap<usize, Vec<&JobResults>> = BTreeMap::new();
        by_alg.entry(0).or_default().extend(jobs.iter());
        let panel = performance_profile(&by_alg).unwrap();
        let line = &panel.lines[0].points;
        let at = |tau: f64| line.iter().find(|p| (p.0 - tau).abs() < 1e-9).unwrap().1;
        assert_eq!(at(0.0), 1.0);
        assert_eq!(at(0.3), 1.0);
        assert!((at(0.5) - 2.0 / 3.0).abs() < 1e-12);
        assert!((at(0.7) - 1.0 / 3.0).abs() < 1e-12);
        assert_eq!(at(1.0), 1.0 / 3.0);
        assert!(line.windows(2).all(|w| w[1].1 <= w[0].1), "non-increasing");
        assert!(panel.x_label.contains("under 5 seeds"), "{}", panel.x_label);
    }

    #[test]
    fn interval_estimates_mark_each_arms_iqm_and_mean_over_its_interval() {
        let jobs = [
            job("eeppo", 1, &[(true, 0.1), (false, 0.1), (false, 0.1)]),
            job("eeppo", 2, &[(true, 0.1), (true, 0.1), (false, 0.1)]),
            job("sac", 1, &[(true, 0.1), (true, 0.1), (true, 0.1)]),
        ];
        let mut by_alg: BTreeMap<usize, Vec<&JobResults>> = BTreeMap::new();
        by_alg.entry(0).or_default().extend(&jobs[..2]);
        by_alg.entry(2).or_default().push(&jobs[2]);
        let panels = interval_estimates(&by_alg).unwrap();
        let mean = &panels[1].lines;
        // EEPPO: mean 1/2 at x = 0, its bar inside [1/3, 2/3]; SAC's one
        // seed at x = 1 with no bar.
        assert!((mean[0].points[0].1 - 0.5).abs() < 1e-12 && mean[0].points[2].0 == 0.0);
        let (lo, hi) = (mean[0].points[3].1, mean[0].points[4].1);
        assert!(lo >= 1.0 / 3.0 - 1e-12 && hi <= 2.0 / 3.0 + 1e-12 && lo < hi);
        assert!(mean[1].points.iter().all(|p| p.1 == 1.0) && mean[1].points[2].0 == 1.0);
        assert!(panels[0].x_label.contains("under 5 seeds"));
    }

    #[test]
    fn steadiness_counts_walking_seeds_and_their_walking_episodes_only() {
        let jobs = [
            // Medians over succeeded episodes: 0.02, 0.04; the fall (1.0)
            // is left out.
            job("eeppo", 1, &[(true, 0.01), (true, 0.03), (false, 1.0)]),
            job("eeppo", 2, &[(true, 0.04), (true, 0.04), (false, 1.0)]),
            // Succeeds on 1 of 3 starts: not a walking seed.
            job("eeppo", 3, &[(true, 0.5), (false, 1.0), (false, 1.0)]),
            job("sac", 1, &[(true, 0.10), (true, 0.10), (true, 0.10)]),
            job("sac", 2, &[(true, 0.12), (true, 0.12), (false, 1.0)]),
        ];
        let mut by_alg: BTreeMap<usize, Vec<&JobResults>> = BTreeMap::new();
        for j in &jobs {
            by_alg.entry(order(&j.algorithm)).or_default().push(j);
        }
        let (md, csv) =
            crate::results::steadiness::tables(&by_alg, crate::results::steadiness::Outcome::Walk);
        assert!(md.contains("| eeppo | 2 of 3 | 0.0300 ["), "{md}");
        assert!(md.contains("| sac | 2 of 2 | 0.1100 ["), "{md}");
        // roll max is 3x, pitch std 0.5x, pitch max 2x the roll std.
        let eeppo_row = csv.lines().find(|l| l.starts_with("eeppo,")).unwrap();
        let mean_of = |k: usize| {
            eeppo_row
                .split(',')
                .nth(2 + 3 * k)
                .unwrap()
                .parse::<f64>()
                .unwrap()
        };
        for (k, factor) in [(0, 1.0), (1, 3.0), (2, 0.5), (3, 2.0)] {
            assert!((mean_of(k) - 0.03 * factor).abs() < 1e-9, "{eeppo_row}");
        }
        // Two seeds against two: every split of the four is one of 6, the
        // observed one the most extreme pair of them (p = 2/6).
        assert!(md.contains("| eeppo | sac | 0.333 |"), "{md}");
    }

    #[test]
    fn compute_adds_up_each_stretch_of_training() {
        let dir = std::env::temp_dir().join(format!("gaitlab_timing_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("timing.csv");
        // Two stretches: 100 s and 250 s to their last checkpoints, then 40 s.
        std::fs::write(
            &path,
            "learner_steps,es_steps,wall_seconds_this_session\n100,0,100.0\n200,0,250.0\n300,0,40.0\n",
        )
        .unwrap();
        assert_eq!(wall_seconds(&path).unwrap(), 290.0);
        std::fs::write(&path, "learner_steps,seconds\n100,1\n").unwrap();
        let err = wall_seconds(&path).unwrap_err().to_string();
        assert!(err.contains("wall_seconds_this_session"), "{err}");
        let _ = std::fs::remove_dir_all(&dir);
        // Jobs of 1, 2 and 3 minutes (job() gives seed k k minutes).
        let jobs: Vec<JobResults> = (1..=3).map(|k| job("eeppo", k, &[(true, 0.1)])).collect();
        let mut by_alg: BTreeMap<usize, Vec<&JobResults>> = BTreeMap::new();
        by_alg.insert(0, jobs.iter().collect());
        let (md, _) = compute(&by_alg);
        assert!(
            md.contains("| eeppo | 3 | 0 | 0 | 0.10 | 2.0 [1.0, 3.0] |"),
            "{md}"
        );
        assert!(md.contains("All arms: 0.1 hours."), "{md}");
    }
}
