//! The 49-D observation, in the paper's list and ETG-RL's order:
//!
//! | slice  | what                                      | ETG scaling        |
//! |--------|-------------------------------------------|--------------------|
//! | 0..3   | base linear velocity, yaw frame (m/s)     | / 0.1              |
//! | 3..7   | foot contacts FR FL RR RL (0/1)           | none               |
//! | 7..10  | roll, pitch, yaw (rad)                    | / 0.1              |
//! | 10..13 | angular velocity, body frame (rad/s)      | / 0.5              |
//! | 13..25 | joint angles, motor order (rad)           | (q - q0) / 0.1     |
//! | 25..37 | joint velocities (rad/s)                  | / 1                |
//! | 37..49 | FTG joint offsets (rad)                   | (x - m) / s, ETG's |
//!
//! The FTG slice uses ETG-RL's own mean and std of its trajectory signal
//! (MetaGym ObservationWrapper.ETG_mean / ETG_std). Those statistics are
//! the A1's: measured on the A1 with ETG-RL's generator. Any robot's ETG
//! observation uses them as they are (the Aliengo's included), so the
//! etg-normalised FTG slice of another robot is scaled by the A1's signal,
//! not centred on its own; the raw observation (`Normalization::Raw`) has
//! no such constant.

use crate::robot::MOTORS;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::robot::RobotState;

pub const OBS_DIM: usize = 49;
pub const VELOCITY: std::ops::Range<usize> = 0..3;
pub const CONTACTS: std::ops::Range<usize> = 3..7;
pub const RPY: std::ops::Range<usize> = 7..10;
pub const RATES: std::ops::Range<usize> = 10..13;
pub const JOINT_ANGLES: std::ops::Range<usize> = 13..25;
pub const JOINT_VELOCITIES: std::ops::Range<usize> = 25..37;
pub const FTG_SIGNAL: std::ops::Range<usize> = 37..49;

/// The A1's ETG trajectory signal, mean per motor (MetaGym
/// ObservationWrapper.ETG_mean, measured on the A1).
const ETG_FTG_MEAN: [f64; MOTORS] = [
    2.1505982e-02,
    3.6674485e-02,
    -6.0444288e-02,
    2.4625482e-02,
    1.5869144e-02,
    -3.2513142e-02,
    2.1506395e-02,
    3.1869926e-02,
    -6.0140789e-02,
    2.4625063e-02,
    1.1628972e-02,
    -3.2163858e-02,
];
/// The A1's ETG trajectory signal, standard deviation per motor
/// (MetaGym ObservationWrapper.ETG_std, measured on the A1).
const ETG_FTG_STD: [f64; MOTORS] = [
    4.5967497e-02,
    2.0340437e-01,
    3.7410179e-01,
    4.6187632e-02,
    1.9441207e-01,
    3.9488649e-01,
    4.5966785e-02,
    2.0323379e-01,
    3.7382501e-01,
    4.6188373e-02,
    1.9457331e-01,
    3.9302582e-01,
];

/// How observations are scaled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Normalization {
    /// Physical units (m/s, rad, rad/s).
    Raw,
    /// ETG-RL's scaling, slice by slice (below).
    Etg,
}

/// Writes the observation of `state` with FTG signal `ftg` into `out`;
/// `pose` is the robot's standing pose (the ETG scaling's joint-angle mean).
pub fn observe(
    state: &RobotState,
    ftg: &[f64; MOTORS],
    mode: Normalization,
    pose: &[f64; MOTORS],
    out: &mut [f64; OBS_DIM],
) {
    let yaw = state.rpy[2];
    let v = Vector3::from(state.base.linear_velocity);
    let (s, c) = yaw.sin_cos();
    let v_yaw = [c * v[0] + s * v[1], -s * v[0] + c * v[1], v[2]];
    let rates = state.base_rotation().inverse() * Vector3::from(state.base.angular_velocity);
    out[VELOCITY].copy_from_slice(&v_yaw);
    for (o, &c) in out[CONTACTS].iter_mut().zip(&state.foot_contact) {
        *o = if c { 1.0 } else { 0.0 };
    }
    out[RPY].copy_from_slice(&state.rpy);
    out[RATES].copy_from_slice(rates.as_slice());
    out[JOINT_ANGLES].copy_from_slice(&state.q);
    out[JOINT_VELOCITIES].copy_from_slice(&state.qd);
    out[FTG_SIGNAL].copy_from_slice(ftg);
    if mode == Normalization::Etg {
        normalize_etg(out, pose);
    }
}

/// ETG-RL's scaling in place (MetaGym's sensors with `normal=1` and the
/// ObservationWrapper's ETG mean and std), joint angles about `pose`.
pub fn normalize_etg(out: &mut [f64; OBS_DIM], pose: &[f64; MOTORS]) {
    out[VELOCITY].iter_mut().for_each(|x| *x /= 0.1);
    out[RPY].iter_mut().for_each(|x| *x /= 0.1);
    out[RATES].iter_mut().for_each(|x| *x /= 0.5);
    for (x, q0) in out[JOINT_ANGLES].iter_mut().zip(pose) {
        *x = (*x - q0) / 0.1;
    }
    for (i, x) in out[FTG_SIGNAL].iter_mut().enumerate() {
        *x = (*x - ETG_FTG_MEAN[i]) / ETG_FTG_STD[i];
    }
}
