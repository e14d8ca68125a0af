//! The env layer as ETG-RL computes it (`layer: etgrl`): MetaGym's
//! A1GymEnv with the ETG wrapper (metagym 0.1.1, metagym/quadrupedal:
//! envs/sensors/robot_sensors.py, envs/env_wrappers/MonitorEnv.py,
//! robots/minitaur.py, robots/a1.py). What differs from the gaitlab layer:
//!
//! - sensors read the state `control_latency` ago (a1.py: 0.002 s, one
//!   substep), blended between substeps: joint angles, joint torques and
//!   velocities (for the energy), base orientation and its rates. Base
//!   position and contacts are read now;
//! - the base velocity observed is a finite difference of base positions
//!   over MetaGym's literal 0.026 s, in the yaw frame of the previous step;
//!   the "joint velocities" are finite differences of the delayed angles
//!   (zero on the reset reading); roll, pitch and yaw are relative to the
//!   reset reading;
//! - the reward's inputs: the delayed roll, pitch, yaw; foot positions from
//!   the delayed joint angles through motion_imitation's leg kinematics
//!   (hip offsets from the base COM), turned to the world by the delayed
//!   orientation; energy |tau . qdot| of one delayed substep times the
//!   control step; "bad" contacts as contact points (not links) off the
//!   feet; velocities over 0.026 s;
//! - reset keeps Bullet's contact manifolds and takes one zero-action control
//!   step (RewardShaping.reset), whose observation is the episode's first;
//!   the reward's previous base and feet are the reset's, so the first
//!   policy step's velocities span two control steps;
//! - the stuck rule looks at the N (ETG: 10) base positions before this
//!   step, padded with the reset position, from step N on.

use crate::robot::MOTORS;
use nalgebra::{UnitQuaternion, Vector3};

use super::config::Normalization;
use super::observation::{self as obs, OBS_DIM};
use crate::robot::latency::SubstepObservation;
use crate::robot::{rpy_from_quaternion, Quadruped, RobotState};

/// MetaGym's literal time step in BaseDisplacementSensor and RewardShaping.
pub const SENSOR_DT: f64 = 0.026;

/// minitaur.py's MapToMinusPiToPi.
fn map_to_minus_pi_pi(a: f64) -> f64 {
    let pi = std::f64::consts::PI;
    let m = a % std::f64::consts::TAU;
    if m >= pi {
        m - std::f64::consts::TAU
    } else if m < -pi {
        m + std::f64::consts::TAU
    } else {
        m
    }
}

/// What MetaGym's sensors and reward see of one control step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EtgrlView {
    /// Delayed, mapped joint angles.
    pub q: [f64; MOTORS],
    /// Delayed roll, pitch, yaw.
    pub rpy: [f64; 3],
    /// Delayed base rates, base frame.
    pub rates: [f64; 3],
    /// z of the body z axis in the world (rot_mat[8], from the delayed
    /// Euler angles).
    pub up_z: f64,
    /// Feet in the base (COM) frame from the delayed angles.
    pub foot_base: [[f64; 3]; 4],
    /// Feet in the world: delayed orientation, current base position.
    pub foot_world: [[f64; 3]; 4],
    /// |tau . qdot| of the delayed substep times the control step, J.
    pub energy: f64,
    /// Contact points of the ground with links other than the feet.
    pub bad_contacts: usize,
}

impl EtgrlView {
    /// The view of `state` (current) and `delayed` (the latency-old record);
    /// `robot` gives the feet and legs, `control_dt` is the control step.
    pub fn new(
        state: &RobotState,
        delayed: &SubstepObservation,
        robot: &Quadruped,
        control_dt: f64,
    ) -> Self {
        let foot_links = &robot.foot_links;
        // motion_imitation's COM_OFFSET: its hip offsets are taken from the
        // base's centre of mass, -COM_OFFSET in the URDF base frame.
        let com = robot.com_offset;
        let q = delayed.q.map(map_to_minus_pi_pi);
        let rpy = rpy_from_quaternion(delayed.orientation);
        // GetBaseOrientation: the quaternion of the delayed Euler angles.
        let r = UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]);
        let up_z = (r * Vector3::z())[2];
        let base = Vector3::from(state.base.position);
        let mut foot_base = [[0.0; 3]; 4];
        let mut foot_world = [[0.0; 3]; 4];
        for leg in 0..4 {
            let f = robot.legs[leg].foot_position([q[3 * leg], q[3 * leg + 1], q[3 * leg + 2]]);
            let local = Vector3::new(f[0] - com[0], f[1] - com[1], f[2] - com[2]);
            foot_base[leg] = [local[0], local[1], local[2]];
            let w = r * local + base;
            foot_world[leg] = [w[0], w[1], w[2]];
        }
        let power: f64 = delayed
            .tau
            .iter()
            .zip(&delayed.qd)
            .map(|(t, v)| t * v)
            .sum();
        let bad_contacts = state
            .link_contacts
            .iter()
            .enumerate()
            .filter(|(k, _)| !foot_links.contains(k))
            .map(|(_, &c)| c.max(0) as usize)
            .sum();
        Self {
            q,
            rpy,
            rates: delayed.body_rates,
            up_z,
            foot_base,
            foot_world,
            energy: power.abs() * control_dt,
            bad_contacts,
        }
    }
}

/// The sensors' memory between steps, and the reward shaping's.
#[derive(Debug, Clone, Default)]
pub struct EtgrlMemory {
    /// BaseDisplacementSensor: last base position and last (delayed) yaw.
    last_base: [f64; 3],
    last_yaw: f64,
    /// IMUSensor: the reset reading of roll, pitch, yaw.
    first_rpy: [f64; 3],
    /// MotorAngleAccSensor: last delayed angles.
    last_q: [f64; MOTORS],
    /// RewardShaping: the base and feet of the last step (the reset's at
    /// the first policy step), and the last 10 base positions, newest first.
    pub last_basepose: [f64; 3],
    pub last_feet: [[f64; 3]; 4],
    /// Newest first; empty when the stuck rule is off.
    pub base_window: Vec<[f64; 3]>,
}

impl EtgrlMemory {
    /// LocomotionGymEnv.reset's sensor resets and the reset reading, and
    /// RewardShaping.reset's bookkeeping (before its zero-action step).
    /// `window`: the stuck rule's window (ETG: 10; 0: off).
    pub fn reset(state: &RobotState, view: &EtgrlView, window: usize) -> Self {
        let base = state.base.position;
        Self {
            last_base: base,
            last_yaw: view.rpy[2],
            first_rpy: view.rpy,
            last_q: view.q,
            last_basepose: base,
            last_feet: view.foot_world,
            base_window: vec![base; window],
        }
    }

    /// The 49-D observation after a step (sensors sorted by name as
    /// LocomotionGymEnv does: BaseDisplacement, FootContactSensor, IMU,
    /// MotorAngleAcc; then the ETG signal), advancing the sensors' memory.
    pub fn observe(
        &mut self,
        state: &RobotState,
        view: &EtgrlView,
        ftg: &[f64; MOTORS],
        control_dt: f64,
        mode: Normalization,
        pose: &[f64; MOTORS],
    ) -> [f64; OBS_DIM] {
        let mut out = [0.0; OBS_DIM];
        let base = state.base.position;
        let d: [f64; 3] = std::array::from_fn(|i| (base[i] - self.last_base[i]) / SENSOR_DT);
        let (s, c) = self.last_yaw.sin_cos();
        out[obs::VELOCITY].copy_from_slice(&[c * d[0] + s * d[1], -s * d[0] + c * d[1], d[2]]);
        for (o, &touch) in out[obs::CONTACTS].iter_mut().zip(&state.foot_contact) {
            *o = if touch { 1.0 } else { 0.0 };
        }
        for i in 0..3 {
            out[obs::RPY.start + i] = view.rpy[i] - self.first_rpy[i];
        }
        out[obs::RATES].copy_from_slice(&view.rates);
        out[obs::JOINT_ANGLES].copy_from_slice(&view.q);
        for i in 0..12 {
            out[obs::JOINT_VELOCITIES.start + i] = (view.q[i] - self.last_q[i]) / control_dt;
        }
        out[obs::FTG_SIGNAL].copy_from_slice(ftg);
        if mode == Normalization::Etg {
            obs::normalize_etg(&mut out, pose);
        }
        self.last_base = base;
        self.last_yaw = view.rpy[2];
        self.last_q = view.q;
        out
    }

    /// After the reward and the fall rules of a policy step.
    pub fn advance(&mut self, state: &RobotState, view: &EtgrlView) {
        self.last_basepose = state.base.position;
        if !self.base_window.is_empty() {
            self.base_window.rotate_right(1);
            self.base_window[0] = state.base.position;
        }
        self.last_feet = view.foot_world;
    }

    /// RewardShaping.terminate's stuck rule: the summed population std of
    /// the window (the positions before this step) is at most `threshold`,
    /// from step `window` on.
    pub fn stuck(&self, steps: usize, threshold: f64) -> bool {
        let window = self.base_window.len();
        if window == 0 || steps < window {
            return false;
        }
        let n = window as f64;
        let std_sum: f64 = (0..3)
            .map(|a| {
                let m = self.base_window.iter().map(|p| p[a]).sum::<f64>() / n;
                (self
                    .base_window
                    .iter()
                    .map(|p| (p[a] - m).powi(2))
                    .sum::<f64>()
                    / n)
                    .sqrt()
            })
            .sum();
        std_sum <= threshold
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angles_map_into_minus_pi_pi_as_minitaur() {
        let pi = std::f64::consts::PI;
        assert_eq!(map_to_minus_pi_pi(-1.8), -1.8);
        assert!((map_to_minus_pi_pi(1.5 * pi) + 0.5 * pi).abs() < 1e-12);
        assert!((map_to_minus_pi_pi(-1.5 * pi) - 0.5 * pi).abs() < 1e-12);
        assert_eq!(map_to_minus_pi_pi(pi), -pi);
    }
}
