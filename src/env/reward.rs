//! The reward: the paper's eq. 5-8, and ETG-RL's shaped variant. Each term
//! is defined here once: its name (`Term`, the per-term log's column), its
//! weight (`RewardConfig`) and its value (`Term::value`). Adding a term is a
//! variant, a weight and a match arm in this file.
//!
//! Paper (eq. 5-8), per control step:
//!   r_v = w_v v_base + w_f sum_f v_foot,f            (forward = world x)
//!   r_s = -w_p sqrt(roll^2 + pitch^2) - w_c n_collision - w_l max(n_off - 2, 0)
//!   r_e = -w_e sum_{substeps} |tau . qdot| dt
//! ETG-RL (MetaGym MonitorEnv.RewardShaping, d_yaw = 0): velocities from
//! finite differences over the control step, capped at the desired speed and
//! gated by yaw; feet summed / 4; the posture term a bounded bonus; energy
//! gated by speed; -1 on termination.

use crate::check::ConfigError;
use serde::{Deserialize, Serialize};

use crate::robot::RobotState;

/// Which reward.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RewardKind {
    /// The paper's eq. 5-8.
    Paper,
    /// ETG-RL's shaped reward (MetaGym MonitorEnv.RewardShaping).
    Etg,
}

/// Reward weights. Defaults: the paper's eq. 5-8 (= ETG-RL's Param_Dict).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RewardConfig {
    pub kind: RewardKind,
    /// Weight of the base forward velocity (paper: 1.0).
    pub base_velocity: f64,
    /// Weight of the sum of the four toes' forward velocities (paper: 0.2).
    pub feet_velocity: f64,
    /// Weight of sqrt(roll^2 + pitch^2) (paper: 0.3).
    pub posture: f64,
    /// Weight of the number of non-foot links touching the ground (paper: 0.1).
    pub collision: f64,
    /// Weight of max(feet off the ground - 2, 0) (paper: 0.1).
    pub lost_contact: f64,
    /// Weight of the energy |tau . qdot| dt (paper: 0.1).
    pub energy: f64,
    /// ETG only: penalty on termination (Param_Dict 'done': 1).
    pub termination: f64,
    /// ETG only: desired speed that caps the velocity terms, m/s (train.py: 0.6).
    pub desired_speed: f64,
    /// Multiplies the total (1; ETG-RL's train.py: 5, the paper's ~3300 scale).
    pub scale: f64,
}

/// The largest reward weight (or scale) accepted in magnitude: the paper's
/// are 0.1-1 (ETG-RL's scale 5); 1e6 times that is a typo, and 1e300
/// overflows a return to infinity.
pub const MAX_REWARD_WEIGHT: f64 = 1e6;

impl RewardConfig {
    /// Every weight, the desired speed and the scale finite and at most
    /// `MAX_REWARD_WEIGHT` in magnitude.
    pub fn check(&self) -> Result<(), ConfigError> {
        for (name, v) in [
            ("base_velocity", self.base_velocity),
            ("feet_velocity", self.feet_velocity),
            ("posture", self.posture),
            ("collision", self.collision),
            ("lost_contact", self.lost_contact),
            ("energy", self.energy),
            ("termination", self.termination),
            ("desired_speed", self.desired_speed),
            ("scale", self.scale),
        ] {
            if !(v.is_finite() && v.abs() <= MAX_REWARD_WEIGHT) {
                return Err(ConfigError::new(format!("reward.{name}"), format!(
                    "reward.{name} must be finite and at most {MAX_REWARD_WEIGHT:e} in magnitude, got {v}"
                )));
            }
        }
        Ok(())
    }
}

impl Default for RewardConfig {
    fn default() -> Self {
        Self {
            kind: RewardKind::Paper,
            base_velocity: 1.0,
            feet_velocity: 0.2,
            posture: 0.3,
            collision: 0.1,
            lost_contact: 0.1,
            energy: 0.1,
            termination: 1.0,
            desired_speed: 0.6,
            scale: 1.0,
        }
    }
}

/// The terms of the reward, in the order they are summed and logged. For
/// `etg` they hold ETG's terms: velocity = 'torso', feet = 'feet', posture =
/// 'up', collision = 'badfoot', lost_contact = 'footcontact', energy =
/// 'tau', termination = 'done'.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Term {
    Velocity,
    Feet,
    Posture,
    Collision,
    LostContact,
    Energy,
    Termination,
}

/// How many terms there are.
pub const TERMS: usize = Term::ALL.len();

impl Term {
    pub const ALL: [Term; 7] = [
        Term::Velocity,
        Term::Feet,
        Term::Posture,
        Term::Collision,
        Term::LostContact,
        Term::Energy,
        Term::Termination,
    ];

    /// The term's name in logs.
    pub fn name(self) -> &'static str {
        match self {
            Term::Velocity => "velocity",
            Term::Feet => "feet",
            Term::Posture => "posture",
            Term::Collision => "collision",
            Term::LostContact => "lost_contact",
            Term::Energy => "energy",
            Term::Termination => "termination",
        }
    }

    /// The term's weighted value for one step (before `scale`).
    fn value(self, cfg: &RewardConfig, step: &StepQuantities) -> f64 {
        let s = step.state;
        match (cfg.kind, self) {
            (RewardKind::Paper, Term::Velocity) => cfg.base_velocity * s.base.linear_velocity[0],
            (RewardKind::Paper, Term::Feet) => {
                cfg.feet_velocity * s.foot_velocity.iter().map(|v| v[0]).sum::<f64>()
            }
            (RewardKind::Paper, Term::Posture) => -cfg.posture * step.tilt,
            (RewardKind::Paper, Term::Energy) => -cfg.energy * step.input.energy,
            (RewardKind::Paper, Term::Termination) => 0.0,
            (RewardKind::Etg, Term::Velocity) => {
                cfg.base_velocity * yaw_gate(s.rpy[2], step.etg_vx.min(cfg.desired_speed))
            }
            (RewardKind::Etg, Term::Feet) => cfg.feet_velocity * yaw_gate(s.rpy[2], step.etg_feet),
            (RewardKind::Etg, Term::Posture) => {
                cfg.posture * (1.0 - c_prec(step.tilt, 0.0, 0.4)) * step.etg_speed_gate
            }
            (RewardKind::Etg, Term::Energy) => {
                -cfg.energy * step.input.energy * step.etg_speed_gate
            }
            (RewardKind::Etg, Term::Termination) => {
                if step.input.terminated {
                    -cfg.termination
                } else {
                    0.0
                }
            }
            // The same in both.
            (_, Term::Collision) => -cfg.collision * step.input.collisions as f64,
            (_, Term::LostContact) => {
                let feet_off = s.foot_contact.iter().filter(|c| !**c).count() as f64;
                -cfg.lost_contact * (feet_off - 2.0).max(0.0)
            }
        }
    }
}

/// Each term of one step's (or one episode's, summed) reward, weighted,
/// before `scale`; `terms[Term::Energy]` reads one.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RewardTerms(pub [f64; TERMS]);

impl std::ops::Index<Term> for RewardTerms {
    type Output = f64;
    fn index(&self, term: Term) -> &f64 {
        &self.0[term as usize]
    }
}

impl RewardTerms {
    /// The total, summed in `Term::ALL`'s order.
    pub fn sum(&self) -> f64 {
        self.0.iter().sum()
    }

    pub fn add(&mut self, other: &RewardTerms) {
        for (a, b) in self.0.iter_mut().zip(other.0) {
            *a += b;
        }
    }

    /// The per-term log's header (`start` and the term names).
    pub fn csv_header() -> String {
        let names: Vec<&str> = Term::ALL.iter().map(|t| t.name()).collect();
        format!("start,{}", names.join(","))
    }
}

impl Serialize for RewardTerms {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = serializer.serialize_map(Some(TERMS))?;
        for term in Term::ALL {
            map.serialize_entry(term.name(), &self[term])?;
        }
        map.end()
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

/// What several terms share, computed once a step.
struct StepQuantities<'a> {
    input: &'a RewardInput<'a>,
    state: &'a RobotState,
    /// sqrt(roll^2 + pitch^2).
    tilt: f64,
    /// ETG: the base's forward speed by finite difference, its gate on the
    /// posture and energy terms, and the feet's capped mean speed.
    etg_vx: f64,
    etg_speed_gate: f64,
    etg_feet: f64,
}

pub fn reward(cfg: &RewardConfig, input: &RewardInput) -> RewardTerms {
    let s = input.state;
    let vd = cfg.desired_speed;
    let etg_vx = (s.base.position[0] - input.previous_base[0]) / input.control_dt;
    let step = StepQuantities {
        input,
        state: s,
        tilt: (s.rpy[0].powi(2) + s.rpy[1].powi(2)).sqrt(),
        etg_vx,
        etg_speed_gate: 1.0 - c_prec(etg_vx.min(vd), vd, 0.5),
        etg_feet: (0..4)
            .map(|f| {
                ((s.foot_position[f][0] - input.previous_feet[f][0]) / input.control_dt).min(vd)
                    / 4.0
            })
            .sum(),
    };
    RewardTerms(Term::ALL.map(|term| term.value(cfg, &step)))
}
