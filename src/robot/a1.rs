//! The Unitree A1: motor order, default pose, foot links, and a world that
//! steps it under the PD motor at a control rate.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::latency::{
    pybullet_base_orientation, pybullet_body_rates, ObservationHistory, SubstepObservation,
};
use super::pd::PdConfig;
use crate::sim::{
    BaseState, BodyId, EngineSettings, GroundSettings, GroundShape, ImportOptions, RobotModel,
    SimError, World,
};

/// Motor order: FR, FL, RR, RL, each abduction (hip), hip (upper), knee (lower).
pub const MOTOR_NAMES: [&str; 12] = [
    "FR_hip_joint",
    "FR_upper_joint",
    "FR_lower_joint",
    "FL_hip_joint",
    "FL_upper_joint",
    "FL_lower_joint",
    "RR_hip_joint",
    "RR_upper_joint",
    "RR_lower_joint",
    "RL_hip_joint",
    "RL_upper_joint",
    "RL_lower_joint",
];

/// Foot links, leg order FR, FL, RR, RL.
pub const FOOT_LINKS: [&str; 4] = ["FR_toe", "FL_toe", "RR_toe", "RL_toe"];

/// Default standing pose [abduction, hip, knee] for every leg (ETG-RL).
pub const DEFAULT_POSE: [f64; 12] = [
    0.0, 0.9, -1.8, 0.0, 0.9, -1.8, 0.0, 0.9, -1.8, 0.0, 0.9, -1.8,
];

/// Everything that sets up an A1 simulation. One YAML file of this shape is
/// read by gaitlab and by the pybullet replay (`tests/pybullet/replay.py`),
/// so the two sides cannot drift apart.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct A1Setup {
    /// URDF path, relative to the working directory.
    pub urdf: PathBuf,
    pub engine: EngineSettings,
    pub import: ImportOptions,
    pub ground: GroundSettings,
    pub motor: PdConfig,
    /// Lateral friction of the four toe links, set after loading as
    /// pybullet's changeDynamics does (motion_imitation/MetaGym: 1). `null`
    /// keeps the URDF's value (Bullet's default 0.5 without a `<contact>`).
    pub foot_lateral_friction: Option<f64>,
    /// Mass and inertia changed after loading, per link (pybullet's
    /// changeDynamics; ETG-RL train.py's fixed dynamic_param). Empty: the
    /// URDF's (MetaGym's default world resets them to the URDF's values).
    pub link_dynamics: Vec<LinkDynamics>,
    /// Simulation substeps per control step. ETG-RL: 13 (0.026 s at 0.002 s).
    pub substeps: u32,
    /// Start height, m (ETG-RL: 0.28; motion_imitation: 0.32): of the frame
    /// `start_frame` names when the world is built, of the base COM on a
    /// reset (pybullet's resetBasePositionAndOrientation).
    pub base_height: f64,
    /// Which frame `base_height` places when the world is built: the URDF
    /// base frame (pybullet's loadURDF) or the base's centre of mass
    /// (MetaGym: the robot is loaded, then reset with
    /// resetBasePositionAndOrientation to COM (0, 0, 0.28)).
    pub start_frame: StartFrame,
    /// Initial joint angles, motor order.
    pub initial_pose: [f64; 12],
    /// Base speed (m/s) above which the state is declared blown up (not a
    /// fall: the physics itself failed); a non-finite state or |z| > 1 km is
    /// always a blow-up.
    pub blow_up_speed: f64,
    /// Sensor latency, s: what the etgrl env layer's sensors read is the
    /// state this long ago (motion_imitation's control_latency; MetaGym's A1
    /// 0.002 = one substep; ETG-RL train.py's dynamic_param 0.0366). The PD
    /// always sees the newest state (pd_latency 0). Not a pybullet setting.
    pub control_latency: f64,
}

impl Default for A1Setup {
    /// The paper's world: MetaGym's A1GymEnv as ETG-RL builds it, default
    /// dynamics (`experiments/sim/metagym.yaml` spells it out): dt 0.002,
    /// 23 solver iterations, 13 substeps, gravity -10, pyramid friction,
    /// robot damping 0, the static-plane ground with friction 5, foot
    /// friction 1, the base COM at 0.28, the PD of `PdConfig::default()`.
    /// Every other value is pybullet's default.
    fn default() -> Self {
        Self {
            urdf: PathBuf::from("assets/a1/a1.urdf"),
            engine: EngineSettings {
                time_step: 0.002,
                gravity: [0.0, 0.0, -10.0],
                solver_iterations: 23,
                cone_friction: false,
                ..EngineSettings::default()
            },
            import: ImportOptions {
                linear_damping: 0.0,
                angular_damping: 0.0,
                ..ImportOptions::default()
            },
            ground: GroundSettings {
                shape: GroundShape::Plane,
                lateral_friction: 5.0,
                ..GroundSettings::default()
            },
            motor: PdConfig::default(),
            foot_lateral_friction: Some(1.0),
            link_dynamics: Vec::new(),
            substeps: 13,
            base_height: 0.28,
            start_frame: StartFrame::Com,
            initial_pose: DEFAULT_POSE,
            blow_up_speed: 100.0,
            control_latency: 0.002,
        }
    }
}

/// The named simulation profiles: the files under `experiments/sim/`,
/// embedded so that they are found from any working directory.
pub const PROFILES: [(&str, &str); 4] = [
    (
        "metagym",
        include_str!("../../experiments/sim/metagym.yaml"),
    ),
    (
        "etgrl_train",
        include_str!("../../experiments/sim/etgrl_train.yaml"),
    ),
    (
        "pybullet",
        include_str!("../../experiments/sim/pybullet.yaml"),
    ),
    (
        "gaitlab_v1",
        include_str!("../../experiments/sim/gaitlab_v1.yaml"),
    ),
];

/// The frame a start height places.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StartFrame {
    /// The URDF base frame (pybullet's loadURDF position).
    Urdf,
    /// The base's centre of mass (resetBasePositionAndOrientation).
    Com,
}

/// A link's mass and principal inertia, scaled from the URDF's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkDynamics {
    /// URDF link name ("trunk" is the base).
    pub link: String,
    /// Factor on the URDF mass.
    pub mass_scale: f64,
    /// Factors on the principal inertia computed at the URDF mass.
    pub inertia_scale: [f64; 3],
}

impl A1Setup {
    /// A named profile (`PROFILES`): metagym, etgrl_train, pybullet,
    /// gaitlab_v1.
    pub fn profile(name: &str) -> Result<Self, SimError> {
        let invalid = |message: String| SimError::Invalid {
            what: format!("simulation profile '{name}'"),
            message,
        };
        let (_, text) = PROFILES.iter().find(|(n, _)| *n == name).ok_or_else(|| {
            let names: Vec<&str> = PROFILES.iter().map(|(n, _)| *n).collect();
            invalid(format!("no such profile; there are {}", names.join(", ")))
        })?;
        let setup: Self = serde_yaml_ng::from_str(text).map_err(|e| invalid(e.to_string()))?;
        setup.validate().map_err(invalid)?;
        Ok(setup)
    }

    /// Reads a setup YAML; unknown keys are errors naming the file.
    pub fn from_yaml_file(path: &Path) -> Result<Self, SimError> {
        let text =
            crate::io::read_yaml(path, "settings file").map_err(|message| SimError::Invalid {
                what: format!("settings file {}", path.display()),
                message,
            })?;
        let setup: Self = serde_yaml_ng::from_str(&text).map_err(|e| SimError::Invalid {
            what: format!("settings file {}", path.display()),
            message: e.to_string(),
        })?;
        setup.validate().map_err(|message| SimError::Invalid {
            what: format!("settings file {}", path.display()),
            message,
        })?;
        Ok(setup)
    }

    pub fn validate(&self) -> Result<(), String> {
        self.engine.validate()?;
        if self.substeps == 0 || self.substeps > 10_000 {
            return Err(format!(
                "substeps must be in 1..=10000, got {}",
                self.substeps
            ));
        }
        for d in &self.link_dynamics {
            let mut all = std::iter::once(d.mass_scale).chain(d.inertia_scale);
            if all.any(|v| !(v.is_finite() && v > 0.0)) {
                return Err(format!(
                    "link_dynamics of link '{}': scales must be finite and > 0, got mass {} inertia {:?}",
                    d.link, d.mass_scale, d.inertia_scale
                ));
            }
        }
        if !(self.control_latency.is_finite() && self.control_latency >= 0.0) {
            return Err(format!(
                "control_latency must be finite and >= 0, got {}",
                self.control_latency
            ));
        }
        if self.motor.torque_limit.is_nan() || self.motor.torque_limit <= 0.0 {
            return Err(format!(
                "motor.torque_limit must be > 0, got {}",
                self.motor.torque_limit
            ));
        }
        Ok(())
    }

    /// Control step, s.
    pub fn control_dt(&self) -> f64 {
        self.engine.time_step * self.substeps as f64
    }
}

/// The A1 as a static description: the model and the index maps into it.
#[derive(Debug, Clone)]
pub struct A1 {
    pub model: RobotModel,
    /// Bullet dof index of each motor, motor order.
    pub motor_dofs: [usize; 12],
    /// Model link index (0 = base) of each foot.
    pub foot_links: [usize; 4],
}

impl A1 {
    pub fn from_urdf(path: &Path) -> Result<Self, SimError> {
        let model = RobotModel::from_urdf(path)?;
        let mut motor_dofs = [0; 12];
        for (i, name) in MOTOR_NAMES.iter().enumerate() {
            motor_dofs[i] = model.dof_index(name)?;
        }
        if model.dof_names().len() != 12 {
            return Err(SimError::Invalid {
                what: format!("URDF file {}", path.display()),
                message: format!(
                    "the A1 has 12 motors, this URDF has {} movable joints",
                    model.dof_names().len()
                ),
            });
        }
        let mut foot_links = [0; 4];
        for (i, name) in FOOT_LINKS.iter().enumerate() {
            foot_links[i] = model.link_index(name)?;
        }
        Ok(Self {
            model,
            motor_dofs,
            foot_links,
        })
    }
}

/// Robot state read after a control step, motor order throughout.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct A1State {
    pub time: f64,
    pub base: BaseState,
    /// Roll, pitch, yaw of the base (extrinsic x-y-z, as pybullet's
    /// getEulerFromQuaternion).
    pub rpy: [f64; 3],
    pub q: [f64; 12],
    pub qd: [f64; 12],
    /// Torque applied in the last substep.
    pub tau: [f64; 12],
    pub foot_contact: [bool; 4],
    /// Foot (toe frame) positions in the world frame.
    pub foot_position: [[f64; 3]; 4],
    /// Foot COM velocities in the world frame.
    pub foot_velocity: [[f64; 3]; 4],
    /// Contact points of each model link (0 = base) with the ground.
    pub link_contacts: [i32; 32],
}

/// Roll, pitch, yaw of a quaternion (x, y, z, w), as pybullet's
/// getEulerFromQuaternion computes them (pybullet.c), operation for
/// operation, including its gimbal-lock branches at |sin pitch| >= 0.99999.
pub fn rpy_from_quaternion(q: [f64; 4]) -> [f64; 3] {
    let [x, y, z, w] = q;
    let (sqx, sqy, sqz, squ) = (x * x, y * y, z * z, w * w);
    let sarg = -2.0 * (x * z - w * y);
    let half_pi = 0.5 * std::f64::consts::PI;
    if sarg <= -0.99999 {
        [0.0, -half_pi, 2.0 * x.atan2(-y)]
    } else if sarg >= 0.99999 {
        [0.0, half_pi, 2.0 * (-x).atan2(y)]
    } else {
        [
            (2.0 * (y * z + w * x)).atan2(squ - sqx - sqy + sqz),
            sarg.asin(),
            (2.0 * (x * y + w * z)).atan2(squ + sqx - sqy - sqz),
        ]
    }
}

/// A world with the ground and one A1, stepped at the control rate.
pub struct A1Sim {
    pub setup: A1Setup,
    pub a1: Arc<A1>,
    world: World,
    ground: BodyId,
    robot: BodyId,
    q_dof: [f64; 12],
    qd_dof: [f64; 12],
    last_tau: [f64; 12],
    /// Substep records for observation latency (the etgrl env layer);
    /// `None` until `record_history` turns it on.
    history: Option<ObservationHistory>,
}

impl A1Sim {
    /// Loads the URDF named by the setup and builds the world.
    pub fn from_setup(setup: &A1Setup) -> Result<Self, SimError> {
        let a1 = Arc::new(A1::from_urdf(&setup.urdf)?);
        Self::new(setup, a1)
    }

    /// Builds the world as the paper's code does: ground first, then the
    /// robot at (0, 0, base_height), then the initial joint angles.
    pub fn new(setup: &A1Setup, a1: Arc<A1>) -> Result<Self, SimError> {
        setup.validate().map_err(|message| SimError::Invalid {
            what: "A1 setup".into(),
            message,
        })?;
        if a1.model.links.len() > 32 {
            return Err(SimError::Invalid {
                what: "robot model".into(),
                message: format!("{} links; at most 32 are supported", a1.model.links.len()),
            });
        }
        let mut world = World::new(&setup.engine)?;
        let ground_model = RobotModel::ground(&setup.ground);
        let ground = world.add_body(
            &ground_model,
            &ImportOptions::default(),
            [0.0; 3],
            [0.0, 0.0, 0.0, 1.0],
        )?;
        let mut model = a1.model.clone();
        if let Some(friction) = setup.foot_lateral_friction {
            for &k in &a1.foot_links {
                model.set_lateral_friction(k, friction);
            }
        }
        for d in &setup.link_dynamics {
            let k = model.link_index(&d.link)?;
            model.scale_dynamics(k, d.mass_scale, d.inertia_scale);
        }
        let robot = world.add_body(
            &model,
            &setup.import,
            [0.0, 0.0, setup.base_height],
            [0.0, 0.0, 0.0, 1.0],
        )?;
        let mut sim = Self {
            setup: setup.clone(),
            a1,
            world,
            ground,
            robot,
            q_dof: [0.0; 12],
            qd_dof: [0.0; 12],
            last_tau: [0.0; 12],
            history: None,
        };
        let pose = setup.initial_pose;
        sim.set_joints(&pose, &[0.0; 12])?;
        if setup.start_frame == StartFrame::Com {
            let h = setup.base_height;
            sim.world
                .reset_base(robot, [0.0, 0.0, h, 0.0, 0.0, 0.0, 1.0], [0.0; 6])?;
        }
        Ok(sim)
    }

    pub fn world(&self) -> &World {
        &self.world
    }

    pub fn robot(&self) -> BodyId {
        self.robot
    }

    pub fn ground(&self) -> BodyId {
        self.ground
    }

    /// Sets joint angles and velocities (motor order).
    pub fn set_joints(&mut self, q: &[f64; 12], qd: &[f64; 12]) -> Result<(), SimError> {
        let mut q_dof = [0.0; 12];
        let mut qd_dof = [0.0; 12];
        for (m, &d) in self.a1.motor_dofs.iter().enumerate() {
            q_dof[d] = q[m];
            qd_dof[d] = qd[m];
        }
        self.world.reset_joints(self.robot, &q_dof, &qd_dof)
    }

    /// Puts the robot back at the origin: base COM at (0, 0, base_height) with
    /// identity orientation and zero velocity, joints at `q`, still; cached
    /// contacts are dropped, so an episode does not depend on the last one.
    pub fn reset(&mut self, q: &[f64; 12]) -> Result<(), SimError> {
        self.reset_with(q, true)
    }

    /// `reset`, optionally keeping the cached contacts: MetaGym's soft reset
    /// (resetBasePositionAndOrientation and resetJointState) leaves Bullet's
    /// contact manifolds in place, so the first substeps after it warm-start
    /// from the last episode's contacts. The history, when recorded, starts
    /// again from the reset state (motion_imitation clears it and records
    /// once; the torque it records is the last one applied).
    pub fn reset_with(&mut self, q: &[f64; 12], clear_contacts: bool) -> Result<(), SimError> {
        self.reset_to(q, 0.0, [0.0; 6], clear_contacts)
    }

    /// `reset_with` from a perturbed start: the base turned by `yaw` about
    /// z and moving at `velocity` (linear, angular; world frame).
    pub fn reset_to(
        &mut self,
        q: &[f64; 12],
        yaw: f64,
        velocity: [f64; 6],
        clear_contacts: bool,
    ) -> Result<(), SimError> {
        let h = self.setup.base_height;
        let (s, c) = (0.5 * yaw).sin_cos();
        // An exact identity for yaw 0 (sin 0 = 0, cos 0 = 1).
        self.world
            .reset_base(self.robot, [0.0, 0.0, h, 0.0, 0.0, s, c], velocity)?;
        self.set_joints(q, &[0.0; 12])?;
        if clear_contacts {
            self.world.clear_contacts(self.robot)?;
        }
        if self.history.is_some() {
            let record = self.substep_record()?;
            if let Some(h) = self.history.as_mut() {
                h.clear();
                h.push(record);
            }
        }
        self.last_tau = [0.0; 12];
        Ok(())
    }

    /// Records motion_imitation's per-substep observation from now on (the
    /// etgrl env layer's sensor latency); the current state is the first
    /// record.
    pub fn record_history(&mut self) -> Result<(), SimError> {
        let mut h = ObservationHistory::new(self.setup.engine.time_step);
        h.push(self.substep_record()?);
        self.history = Some(h);
        Ok(())
    }

    /// The record `latency` s ago; `None` unless `record_history` is on.
    pub fn delayed_observation(&self, latency: f64) -> Option<SubstepObservation> {
        self.history.as_ref().and_then(|h| h.delayed(latency))
    }

    fn substep_record(&mut self) -> Result<SubstepObservation, SimError> {
        let (q, qd) = self.joints()?;
        let base = self.world.base_state(self.robot)?;
        // As motion_imitation reads them through pybullet: orientation and
        // rates in single precision (`latency.rs`).
        let orientation = pybullet_base_orientation(base.orientation);
        Ok(SubstepObservation {
            q,
            qd,
            tau: self.last_tau,
            orientation,
            body_rates: pybullet_body_rates(orientation, base.angular_velocity),
        })
    }

    /// Joint angles and velocities in motor order.
    pub fn joints(&mut self) -> Result<([f64; 12], [f64; 12]), SimError> {
        self.world
            .joint_state(self.robot, &mut self.q_dof, &mut self.qd_dof)?;
        let q = std::array::from_fn(|m| self.q_dof[self.a1.motor_dofs[m]]);
        let qd = std::array::from_fn(|m| self.qd_dof[self.a1.motor_dofs[m]]);
        Ok((q, qd))
    }

    /// Applies torques (motor order) and takes one simulation substep.
    pub fn substep_torques(&mut self, tau: &[f64; 12]) -> Result<(), SimError> {
        let mut tau_dof = [0.0; 12];
        for (m, &d) in self.a1.motor_dofs.iter().enumerate() {
            tau_dof[d] = tau[m];
        }
        self.world.set_joint_torques(self.robot, &tau_dof)?;
        self.world.step();
        self.last_tau = *tau;
        if self.history.is_some() {
            let record = self.substep_record()?;
            if let Some(h) = self.history.as_mut() {
                h.push(record);
            }
        }
        Ok(())
    }

    /// One control step: the PD toward `targets` (motor order), recomputed
    /// every substep. Non-finite targets and a blown-up state are errors.
    /// Returns the motor energy of the step, sum over substeps and joints of
    /// |tau . qdot| dt (J), with qdot the velocity the PD saw.
    pub fn control_step(&mut self, targets: &[f64; 12]) -> Result<f64, SimError> {
        if targets.iter().any(|t| !t.is_finite()) {
            return Err(SimError::NonFinite {
                what: "joint target".into(),
                time: self.world.time(),
                values: targets.to_vec(),
            });
        }
        let dt = self.setup.engine.time_step;
        let mut energy = 0.0;
        for _ in 0..self.setup.substeps {
            let (q, qd) = self.joints()?;
            let tau = self.setup.motor.torques(targets, &q, &qd);
            energy += tau.iter().zip(&qd).map(|(t, v)| t * v).sum::<f64>().abs() * dt;
            self.substep_torques(&tau)?;
        }
        self.check_blow_up()?;
        Ok(energy)
    }

    /// One control step with zero torque (the motors limp).
    pub fn limp_step(&mut self) -> Result<(), SimError> {
        for _ in 0..self.setup.substeps {
            self.substep_torques(&[0.0; 12])?;
        }
        self.check_blow_up()
    }

    fn check_blow_up(&mut self) -> Result<(), SimError> {
        let base = self.world.base_state(self.robot)?;
        let (q, qd) = self.joints()?;
        let values = base
            .position
            .iter()
            .chain(&base.orientation)
            .chain(&base.linear_velocity)
            .chain(&base.angular_velocity)
            .chain(&q)
            .chain(&qd);
        if values.clone().any(|v| !v.is_finite()) {
            return Err(SimError::BlownUp {
                time: self.world.time(),
                message: format!("non-finite state: base {base:?}, q {q:?}, qd {qd:?}"),
            });
        }
        let speed = base
            .linear_velocity
            .iter()
            .map(|v| v * v)
            .sum::<f64>()
            .sqrt();
        let limit = self.setup.blow_up_speed;
        if speed > limit || base.position[2].abs() > 1e3 {
            return Err(SimError::BlownUp {
                time: self.world.time(),
                message: format!(
                    "base speed {speed:.3e} m/s (limit {limit}) at position {:?}",
                    base.position
                ),
            });
        }
        Ok(())
    }

    /// Reads the full robot state.
    pub fn state(&mut self) -> Result<A1State, SimError> {
        let base = self.world.base_state(self.robot)?;
        let (q, qd) = self.joints()?;
        let links = self.world.link_states(self.robot)?;
        let n = self.a1.model.links.len();
        let mut counts = [0i32; 32];
        let mut forces = [0f64; 32];
        self.world
            .contacts(self.robot, self.ground, &mut counts[..n], &mut forces[..n])?;
        let mut s = A1State {
            time: self.world.time(),
            base,
            rpy: rpy_from_quaternion(base.orientation),
            q,
            qd,
            tau: self.last_tau,
            link_contacts: counts,
            ..Default::default()
        };
        for (f, &k) in self.a1.foot_links.iter().enumerate() {
            s.foot_contact[f] = counts[k] > 0;
            s.foot_position[f] = links[k - 1].position;
            s.foot_velocity[f] = links[k - 1].linear_velocity;
        }
        Ok(s)
    }
}
