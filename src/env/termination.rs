//! When an episode ends: the fall rules (ETG-RL's MonitorEnv.terminate),
//! each a setting of `TerminationConfig`, and the reasons an episode ends.
//! Adding a rule is a setting, an `EndReason` (with its place in
//! `EndReason::ALL` and its `name`) and a check, all in this file; every
//! table and CSV takes the reasons from `EndReason::ALL`.

use serde::{Deserialize, Serialize};

use crate::robot::RobotState;

/// Fall rules (ETG-RL's MonitorEnv.terminate), each a value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TerminationConfig {
    /// Body z-axis tilt beyond which the robot has fallen, degrees (60:
    /// R[2][2] < 0.5).
    pub max_tilt_deg: f64,
    /// The base is too low when the mean foot height in the base frame is
    /// above -this, m (0.1).
    pub min_foot_depth: f64,
    /// A foot above the base counts as a fall (ETG: yes).
    pub foot_above_base: bool,
    /// |yaw| beyond which the episode ends, rad. `null` (the default): no
    /// heading limit, the paper's rule (a fall is the only termination);
    /// ETG-RL's MonitorEnv: 0.6.
    pub max_abs_yaw: Option<f64>,
    /// ETG's "stuck" rule: the summed std of the last N base positions at or
    /// below `stuck_std` ends the episode. 0 disables it (ETG: 10, 2e-4).
    pub stuck_window: usize,
    pub stuck_std: f64,
}

impl Default for TerminationConfig {
    fn default() -> Self {
        Self {
            max_tilt_deg: 60.0,
            min_foot_depth: 0.1,
            foot_above_base: true,
            max_abs_yaw: None,
            stuck_window: 0,
            stuck_std: 2e-4,
        }
    }
}

/// Why an episode ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum EndReason {
    Tilt,
    BaseTooLow,
    FootAboveBase,
    Yaw,
    Stuck,
    /// The 600-step limit: a truncation, not a termination.
    TimeLimit,
}

impl EndReason {
    /// Every end reason, in table order.
    pub const ALL: [EndReason; 6] = [
        EndReason::Tilt,
        EndReason::BaseTooLow,
        EndReason::FootAboveBase,
        EndReason::Yaw,
        EndReason::Stuck,
        EndReason::TimeLimit,
    ];

    /// The name written in tables and CSV files.
    pub fn name(self) -> &'static str {
        match self {
            EndReason::Tilt => "tilt",
            EndReason::BaseTooLow => "base_too_low",
            EndReason::FootAboveBase => "foot_above_base",
            EndReason::Yaw => "heading",
            EndReason::Stuck => "stuck",
            EndReason::TimeLimit => "time_limit",
        }
    }
}

/// The fall rules that look at one instant (ETG-RL's MonitorEnv.terminate
/// without the stuck rule): `up_z` is the world z of the body z axis,
/// `foot_z` the feet's heights in the base frame.
pub fn posture_fall(
    t: &TerminationConfig,
    up_z: f64,
    foot_z: [f64; 4],
    yaw: f64,
) -> Option<EndReason> {
    if up_z < t.max_tilt_deg.to_radians().cos() {
        return Some(EndReason::Tilt);
    }
    if foot_z.iter().sum::<f64>() / 4.0 > -t.min_foot_depth {
        return Some(EndReason::BaseTooLow);
    }
    if t.foot_above_base && foot_z.iter().any(|z| *z > 0.0) {
        return Some(EndReason::FootAboveBase);
    }
    if t.max_abs_yaw.is_some_and(|limit| yaw.abs() > limit) {
        return Some(EndReason::Yaw);
    }
    None
}

/// The fall rules (ETG-RL's MonitorEnv.terminate) on a state, with the base
/// positions of the episode so far (for the stuck rule).
pub fn fall_reason(
    t: &TerminationConfig,
    s: &RobotState,
    base_history: &[[f64; 3]],
) -> Option<EndReason> {
    let r = s.base_rotation();
    let up_z = (r * nalgebra::Vector3::z())[2];
    let base = nalgebra::Vector3::from(s.base.position);
    let foot_z: [f64; 4] = std::array::from_fn(|f| {
        (r.inverse() * (nalgebra::Vector3::from(s.foot_position[f]) - base))[2]
    });
    if let Some(reason) = posture_fall(t, up_z, foot_z, s.rpy[2]) {
        return Some(reason);
    }
    if t.stuck_window > 0 && base_history.len() >= t.stuck_window {
        let h = &base_history[base_history.len() - t.stuck_window..];
        let n = h.len() as f64;
        let std_sum: f64 = (0..3)
            .map(|a| {
                let m = h.iter().map(|p| p[a]).sum::<f64>() / n;
                (h.iter().map(|p| (p[a] - m).powi(2)).sum::<f64>() / n).sqrt()
            })
            .sum();
        if std_sum <= t.stuck_std {
            return Some(EndReason::Stuck);
        }
    }
    None
}
