//! The reward: the paper's eq. 5-8, and ETG-RL's shaped variant.
//!
//! Paper (eq. 5-8), per control step:
//!   r_v = w_v v_base + w_f sum_f v_foot,f            (forward = world x)
//!   r_s = -w_p sqrt(roll^2 + pitch^2) - w_c n_collision - w_l max(n_off - 2, 0)
//!   r_e = -w_e sum_{substeps} |tau . qdot| dt
//! ETG-RL (MetaGym MonitorEnv.RewardShaping, d_yaw = 0): velocities from
//! finite differences over the control step, capped at the desired speed and
//! gated by yaw; feet summed / 4; the posture term a bounded bonus; energy
//! gated by speed; -1 on termination.

use super::config::{RewardConfig, RewardKind};
use crate::robot::RobotState;

/// Each term of one step's reward, already weighted (before `scale`). For
/// `etg`, the fields hold ETG's terms: velocity = 'torso', feet = 'feet',
/// posture = 'up', collision = 'badfoot', lost_contact = 'footcontact',
/// energy = 'tau', termination = 'done'.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct RewardTerms {
    pub velocity: f64,
    pub feet: f64,
    pub posture: f64,
    pub collision: f64,
    pub lost_contact: f64,
    pub energy: f64,
    pub termination: f64,
}

impl RewardTerms {
    pub const NAMES: [&'static str; 7] = [
        "velocity",
        "feet",
        "posture",
        "collision",
        "lost_contact",
        "energy",
        "termination",
    ];

    pub fn sum(&self) -> f64 {
        self.as_array().iter().sum()
    }

    pub fn as_array(&self) -> [f64; 7] {
        [
            self.velocity,
            self.feet,
            self.posture,
            self.collision,
            self.lost_contact,
            self.energy,
            self.termination,
        ]
    }

    pub fn add(&mut self, other: &RewardTerms) {
        self.velocity += other.velocity;
        self.feet += other.feet;
        self.posture += other.posture;
        self.collision += other.collision;
        self.lost_contact += other.lost_contact;
        self.energy += other.energy;
        self.termination += other.termination;
    }
}

/// What the reward sees of one control step.
pub struct RewardInput<'a> {
    pub state: &'a RobotState,
    /// Base position and foot positions at the start of the step (ETG's
    /// finite differences).
    pub previous_base: [f64; 3],
    pub previous_feet: [[f64; 3]; 4],
    pub control_dt: f64,
    /// Sum over substeps of |tau . qdot| dt, J.
    pub energy: f64,
    /// Non-foot links touching the ground.
    pub collisions: usize,
    pub terminated: bool,
}

/// ETG's c_prec: tanh(((v - t) atanh(sqrt(0.95)) / m)^2), 0 at v = t and
/// 0.95 at |v - t| = m.
fn c_prec(v: f64, t: f64, m: f64) -> f64 {
    let w = 0.95f64.sqrt().atanh() / m;
    ((v - t) * w).powi(2).tanh()
}

/// ETG's re_rot with d_yaw = 0: scales a reward down as |yaw| grows.
fn yaw_gate(yaw: f64, r: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let k = [0.0, tau, -tau]
        .iter()
        .map(|off| 1.0 - c_prec(yaw, *off, 0.5))
        .fold(f64::NEG_INFINITY, f64::max);
    (k * r).min(r)
}

pub fn reward(cfg: &RewardConfig, input: &RewardInput) -> RewardTerms {
    let s = input.state;
    let feet_off = s.foot_contact.iter().filter(|c| !**c).count() as f64;
    let lost_contact = -cfg.lost_contact * (feet_off - 2.0).max(0.0);
    let collision = -cfg.collision * input.collisions as f64;
    let tilt = (s.rpy[0].powi(2) + s.rpy[1].powi(2)).sqrt();
    match cfg.kind {
        RewardKind::Paper => RewardTerms {
            velocity: cfg.base_velocity * s.base.linear_velocity[0],
            feet: cfg.feet_velocity * s.foot_velocity.iter().map(|v| v[0]).sum::<f64>(),
            posture: -cfg.posture * tilt,
            collision,
            lost_contact,
            energy: -cfg.energy * input.energy,
            termination: 0.0,
        },
        RewardKind::Etg => {
            let vd = cfg.desired_speed;
            let vx = (s.base.position[0] - input.previous_base[0]) / input.control_dt;
            let yaw = s.rpy[2];
            let speed_gate = 1.0 - c_prec(vx.min(vd), vd, 0.5);
            let feet: f64 = (0..4)
                .map(|f| {
                    ((s.foot_position[f][0] - input.previous_feet[f][0]) / input.control_dt).min(vd)
                        / 4.0
                })
                .sum();
            RewardTerms {
                velocity: cfg.base_velocity * yaw_gate(yaw, vx.min(vd)),
                feet: cfg.feet_velocity * yaw_gate(yaw, feet),
                posture: cfg.posture * (1.0 - c_prec(tilt, 0.0, 0.4)) * speed_gate,
                collision,
                lost_contact,
                energy: -cfg.energy * input.energy * speed_gate,
                termination: if input.terminated {
                    -cfg.termination
                } else {
                    0.0
                },
            }
        }
    }
}
