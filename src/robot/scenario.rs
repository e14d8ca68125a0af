//! Joint-target sequences for `gaitlab sim` and the pybullet cross-check:
//! named scenarios and replay from CSV. One row per control step, 12 targets
//! in motor order.

use super::MOTORS;
use std::path::Path;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::sim::SimError;

/// What drives the joints during a run.
#[derive(Debug, Clone, PartialEq)]
pub enum Drive {
    /// PD toward one target row per control step.
    Targets(Vec<[f64; MOTORS]>),
    /// Zero torque for this many control steps (the robot collapses).
    Limp(usize),
}

impl Drive {
    pub fn steps(&self) -> usize {
        match self {
            Drive::Targets(t) => t.len(),
            Drive::Limp(n) => *n,
        }
    }
}

/// Hold `pose` (the robot's standing pose).
pub fn stand(pose: &[f64; MOTORS], steps: usize) -> Vec<[f64; MOTORS]> {
    vec![*pose; steps]
}

/// An open-loop diagonal trot (FR+RL, then FL+RR): the hip pitch swings by
/// `hip_amplitude` about the standing `pose` and the knee folds by up to
/// `knee_lift` during the swing half (thigh moving forward).
pub fn trot(
    pose: &[f64; MOTORS],
    steps: usize,
    control_dt: f64,
    period: f64,
) -> Vec<[f64; MOTORS]> {
    let hip_amplitude = 0.25;
    let knee_lift = 0.5;
    let leg_phase = [0.0, std::f64::consts::PI, std::f64::consts::PI, 0.0];
    (0..steps)
        .map(|k| {
            let t = k as f64 * control_dt;
            let mut row = *pose;
            for (leg, phase) in leg_phase.iter().enumerate() {
                let theta = 2.0 * std::f64::consts::PI * t / period + phase;
                row[3 * leg + 1] += hip_amplitude * theta.sin();
                row[3 * leg + 2] -= knee_lift * (-theta.cos()).max(0.0);
            }
            row
        })
        .collect()
}

/// A smooth random target sequence: per joint, a sum of three sinusoids with
/// seeded amplitudes, frequencies (0.3-2 Hz) and phases around the standing
/// `pose`.
pub fn smooth_random(
    pose: &[f64; MOTORS],
    steps: usize,
    control_dt: f64,
    seed: u64,
) -> Vec<[f64; MOTORS]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let amplitude = [0.15, 0.25, 0.3];
    let waves: Vec<[(f64, f64, f64); 3]> = (0..12)
        .map(|j| {
            std::array::from_fn(|_| {
                (
                    rng.gen_range(0.3..1.0) * amplitude[j % 3] / 3.0,
                    rng.gen_range(0.3..2.0),
                    rng.gen_range(0.0..std::f64::consts::TAU),
                )
            })
        })
        .collect();
    (0..steps)
        .map(|k| {
            let t = k as f64 * control_dt;
            std::array::from_fn(|j| {
                pose[j]
                    + waves[j]
                        .iter()
                        .map(|(a, f, p)| a * (std::f64::consts::TAU * f * t + p).sin())
                        .sum::<f64>()
            })
        })
        .collect()
}

/// The most control steps a targets CSV may hold.
pub const MAX_TARGET_ROWS: usize = 100_000;
/// The largest targets CSV read.
pub const MAX_TARGETS_BYTES: u64 = 64 << 20;

/// Reads a targets CSV: one row per control step, 12 numbers in motor order.
/// A first row that is not numeric is taken as a header.
pub fn read_targets_csv(path: &Path) -> Result<Vec<[f64; MOTORS]>, SimError> {
    let invalid = |message: String| SimError::Invalid {
        what: format!("targets file {}", path.display()),
        message,
    };
    let text =
        crate::io::read_bounded(path, MAX_TARGETS_BYTES).map_err(|e| invalid(e.to_string()))?;
    let mut rows = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if rows.len() == MAX_TARGET_ROWS {
            return Err(invalid(format!(
                "more than {MAX_TARGET_ROWS} rows (control steps, {:.0} min of robot time at 26 ms); split it",
                MAX_TARGET_ROWS as f64 * 0.026 / 60.0
            )));
        }
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let parsed: Result<Vec<f64>, _> = cells.iter().map(|c| c.parse::<f64>()).collect();
        let values = match parsed {
            Ok(v) => v,
            Err(_) if i == 0 => continue, // header
            Err(_) => return Err(invalid(format!("line {}: not numbers: '{line}'", i + 1))),
        };
        if values.len() != 12 {
            return Err(invalid(format!(
                "line {}: {} columns, expected 12 (motor order)",
                i + 1,
                values.len()
            )));
        }
        if let Some(bad) = values.iter().find(|v| !v.is_finite()) {
            return Err(invalid(format!("line {}: non-finite target {bad}", i + 1)));
        }
        rows.push(std::array::from_fn(|j| values[j]));
    }
    if rows.is_empty() {
        return Err(invalid("no target rows".into()));
    }
    Ok(rows)
}

/// Writes targets in the format `read_targets_csv` reads; the header names
/// the columns by leg and role (motor order), for any quadruped.
pub fn write_targets_csv(path: &Path, rows: &[[f64; MOTORS]]) -> std::io::Result<()> {
    let mut header = Vec::new();
    for leg in ["FR", "FL", "RR", "RL"] {
        for joint in ["abduction", "hip", "knee"] {
            header.push(format!("{leg}_{joint}"));
        }
    }
    let mut out = header.join(",");
    out.push('\n');
    for row in rows {
        let cells: Vec<String> = row.iter().map(|v| format!("{v:.17e}")).collect();
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    crate::io::write_user_path(path, out.as_bytes())
}
