//! Running a drive on a quadruped's world and recording one state per control step.

use std::fmt::Write as _;
use std::path::Path;

use serde::Serialize;

use super::quadruped::{QuadrupedSim, RobotState};
use super::scenario::Drive;
use crate::sim::SimError;

/// Runs the drive; returns the state after each control step.
pub fn run_drive(sim: &mut QuadrupedSim, drive: &Drive) -> Result<Vec<RobotState>, SimError> {
    let mut states = Vec::with_capacity(drive.steps());
    match drive {
        Drive::Targets(rows) => {
            for row in rows {
                sim.control_step(row)?;
                states.push(sim.state()?);
            }
        }
        Drive::Limp(n) => {
            for _ in 0..*n {
                sim.limp_step()?;
                states.push(sim.state()?);
            }
        }
    }
    Ok(states)
}

/// The columns of a trajectory CSV, shared with `tests/pybullet/replay.py`.
pub fn trajectory_header() -> Vec<String> {
    let mut h: Vec<String> = [
        "t", "x", "y", "z", "roll", "pitch", "yaw", "vx", "vy", "vz", "wx", "wy", "wz",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    h.extend((0..12).map(|i| format!("q{i}")));
    h.extend((0..12).map(|i| format!("qd{i}")));
    h.extend(
        ["c_FR", "c_FL", "c_RR", "c_RL"]
            .iter()
            .map(|s| s.to_string()),
    );
    for leg in ["FR", "FL", "RR", "RL"] {
        for axis in ["x", "y", "z"] {
            h.push(format!("foot_{leg}_{axis}"));
        }
    }
    h
}

/// One CSV row per state, full precision.
pub fn trajectory_csv(states: &[RobotState]) -> String {
    let mut out = trajectory_header().join(",");
    out.push('\n');
    for s in states {
        let mut cells: Vec<f64> = vec![s.time];
        cells.extend(s.base.position);
        cells.extend(s.rpy);
        cells.extend(s.base.linear_velocity);
        cells.extend(s.base.angular_velocity);
        cells.extend(s.q);
        cells.extend(s.qd);
        cells.extend(s.foot_contact.iter().map(|&c| if c { 1.0 } else { 0.0 }));
        for p in &s.foot_position {
            cells.extend(p);
        }
        let mut line = String::new();
        for (i, v) in cells.iter().enumerate() {
            if i > 0 {
                line.push(',');
            }
            let _ = write!(line, "{v:.17e}");
        }
        out.push_str(&line);
        out.push('\n');
    }
    out
}

pub fn write_trajectory_csv(path: &Path, states: &[RobotState]) -> std::io::Result<()> {
    crate::io::write_user_path(path, trajectory_csv(states).as_bytes())
}

/// The one-line summary `gaitlab sim` prints.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct RunSummary {
    pub steps: usize,
    pub mean_base_height: f64,
    pub forward_displacement: f64,
    /// The body z-axis tilted past 60 degrees or the base dropped below
    /// 0.12 m at some step.
    pub fell: bool,
}

/// Summary of a run that started with the base at `start_x`.
pub fn summarize(states: &[RobotState], start_x: f64) -> RunSummary {
    let n = states.len().max(1) as f64;
    let fell = states.iter().any(|s| {
        let [x, y, _, _] = s.base.orientation;
        let up_z = 1.0 - 2.0 * (x * x + y * y); // R[2][2]
        up_z < 0.5 || s.base.position[2] < 0.12
    });
    RunSummary {
        steps: states.len(),
        mean_base_height: states.iter().map(|s| s.base.position[2]).sum::<f64>() / n,
        forward_displacement: states
            .last()
            .map(|s| s.base.position[0] - start_x)
            .unwrap_or(0.0),
        fell,
    }
}
