//! Figs. 4, 6, 7 and 8: the final policy of each arm's first seed over
//! time, and its feet in the body frame.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::experiment::error::Result;
use crate::plot::{save_panels, Line, Panel};
use crate::results::job_results::{JobResults, TrajectoryRow, FEET};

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
pub(super) fn final_policy_figures(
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
