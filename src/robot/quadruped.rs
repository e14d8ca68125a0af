//! A quadruped as a static description (its spec and URDF, the index maps
//! into the model, the leg geometry) and a world that steps the robot
//! under the PD motor at a control rate, built from a `SimSetup`
//! (`setup.rs`).

use std::path::Path;
use std::sync::Arc;

use super::kinematics::LegGeometry;
use super::latency::{
    pybullet_base_orientation, pybullet_body_rates, ObservationHistory, SubstepObservation,
};
use super::setup::{SimSetup, StartFrame};
use super::spec::RobotSpec;
use super::{LEGS, MOTORS};
use crate::sim::mujoco::{bullet_mass_properties, MujocoWorld, Scene};
use crate::sim::{BaseState, BodyId, BulletWorld, ImportOptions, RobotModel, SimError, World};

/// A quadruped as a static description, built once from its spec and URDF:
/// the model, the index maps into it, the leg geometry.
#[derive(Debug, Clone)]
pub struct Quadruped {
    pub spec: RobotSpec,
    pub model: RobotModel,
    /// Bullet dof index of each motor, motor order.
    pub motor_dofs: [usize; MOTORS],
    /// Model link index (0 = base) of each foot.
    pub foot_links: [usize; LEGS],
    /// Each leg's geometry (FR, FL, RR, RL), read from the URDF.
    pub legs: [LegGeometry; LEGS],
    /// The base's centre of mass in the URDF base frame, m (the base link's
    /// inertial origin), which turns COM-relative foot targets into
    /// URDF-frame ones.
    pub com_offset: [f64; 3],
}

impl Quadruped {
    /// The robot a setup names: its spec (`setup.robot`) and URDF
    /// (`setup.urdf`).
    /// Errors name the spec as well as the URDF, joint or link at fault.
    pub fn load(setup: &SimSetup) -> Result<Self, SimError> {
        // Errors of the URDF name the URDF (already in their message), and
        // the spec too where the URDF is the spec's own or does not fit it;
        // a URDF given instead of the spec's (`--urdf`) is named alone.
        let spec = RobotSpec::from_file(&setup.robot)?;
        let the_specs_urdf = spec.urdf == setup.urdf;
        Self::new(spec, &setup.urdf).map_err(|e| match e {
            SimError::MissingJoint { .. } | SimError::MissingLink { .. } => SimError::Invalid {
                what: format!("robot spec {}", setup.robot.display()),
                message: e.to_string(),
            },
            e if the_specs_urdf => SimError::Invalid {
                what: format!("robot spec {}", setup.robot.display()),
                message: e.to_string(),
            },
            other => other,
        })
    }

    /// The robot of `spec` on the URDF at `urdf`.
    pub fn new(spec: RobotSpec, urdf: &Path) -> Result<Self, SimError> {
        let model = RobotModel::from_urdf(urdf)?;
        let mut motor_dofs = [0; MOTORS];
        for (i, name) in spec.motors.iter().enumerate() {
            motor_dofs[i] = model.dof_index(name)?;
        }
        if model.dof_names().len() != MOTORS {
            return Err(SimError::Invalid {
                what: format!("URDF file {}", urdf.display()),
                message: format!(
                    "a quadruped has {MOTORS} motors, this URDF has {} movable joints",
                    model.dof_names().len()
                ),
            });
        }
        let mut foot_links = [0; LEGS];
        for (i, name) in spec.feet.iter().enumerate() {
            foot_links[i] = model.link_index(name)?;
        }
        let mut legs = [LegGeometry::default(); LEGS];
        for (leg, geometry) in legs.iter_mut().enumerate() {
            let joints: [&str; 3] = std::array::from_fn(|j| spec.motors[3 * leg + j].as_str());
            *geometry = LegGeometry::from_model(&model, joints, &spec.feet[leg]).map_err(|e| {
                SimError::Invalid {
                    what: format!("URDF file {} (robot spec '{}')", urdf.display(), spec.name),
                    message: e.0,
                }
            })?;
        }
        let com_offset = model.links[0].desc.inertial_xyz;
        Ok(Self {
            spec,
            model,
            motor_dofs,
            foot_links,
            legs,
            com_offset,
        })
    }

    /// The standing pose, motor order: the base of every action.
    pub fn default_pose(&self) -> &[f64; MOTORS] {
        &self.spec.default_pose
    }
}

/// Robot state read after a control step, motor order throughout.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RobotState {
    pub time: f64,
    pub base: BaseState,
    /// Roll, pitch, yaw of the base (extrinsic x-y-z, as pybullet's
    /// getEulerFromQuaternion).
    pub rpy: [f64; 3],
    pub q: [f64; MOTORS],
    pub qd: [f64; MOTORS],
    /// Torque applied in the last substep.
    pub tau: [f64; MOTORS],
    pub foot_contact: [bool; 4],
    /// Foot (toe frame) positions in the world frame.
    pub foot_position: [[f64; 3]; 4],
    /// Foot COM velocities in the world frame.
    pub foot_velocity: [[f64; 3]; 4],
    /// Contact points of each model link (0 = base) with the ground.
    pub link_contacts: [i32; 32],
}

impl RobotState {
    /// The base's orientation as a rotation (from `base.orientation`, x y z
    /// w).
    pub fn base_rotation(&self) -> nalgebra::UnitQuaternion<f64> {
        let [x, y, z, w] = self.base.orientation;
        nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, x, y, z))
    }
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

/// A world with the ground and one quadruped, stepped at the control rate.
pub struct QuadrupedSim {
    pub setup: SimSetup,
    pub quadruped: Arc<Quadruped>,
    world: World,
    ground: BodyId,
    robot: BodyId,
    q_dof: [f64; MOTORS],
    qd_dof: [f64; MOTORS],
    last_tau: [f64; MOTORS],
    /// Substep records for observation latency (the etgrl env layer);
    /// `None` until `record_history` turns it on.
    history: Option<ObservationHistory>,
}

impl QuadrupedSim {
    /// Loads the URDF named by the setup and builds the world.
    pub fn from_setup(setup: &SimSetup) -> Result<Self, SimError> {
        let a1 = Arc::new(Quadruped::load(setup)?);
        Self::new(setup, a1)
    }

    /// Builds the world as the paper's code does: ground first, then the
    /// robot at (0, 0, base_height), then the initial joint angles.
    pub fn new(setup: &SimSetup, a1: Arc<Quadruped>) -> Result<Self, SimError> {
        setup.check().map_err(|source| SimError::Setting {
            what: "simulation setup".into(),
            source,
        })?;
        if a1.model.links.len() > 32 {
            return Err(SimError::Invalid {
                what: "robot model".into(),
                message: format!("{} links; at most 32 are supported", a1.model.links.len()),
            });
        }
        let ground_model = RobotModel::ground(&setup.ground);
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
        let base_xyz = [0.0, 0.0, setup.base_height];
        let identity = [0.0, 0.0, 0.0, 1.0];
        let (world, ground, robot) = match &setup.mujoco {
            None => {
                let mut world = BulletWorld::new(&setup.engine)?;
                let ground =
                    world.add_body(&ground_model, &ImportOptions::default(), [0.0; 3], identity)?;
                let robot = world.add_body(&model, &setup.import, base_xyz, identity)?;
                (World::Bullet(world), ground, robot)
            }
            Some(settings) => {
                let mass = bullet_mass_properties(&model, &setup.import)?;
                let scene = Scene {
                    time_step: setup.engine.time_step,
                    gravity: setup.engine.gravity,
                    settings,
                    ground: &ground_model,
                    robot: &model,
                    mass: &mass,
                    base_xyz,
                    base_quat: identity,
                };
                let world = MujocoWorld::new(&scene)?;
                let [ground, robot] = crate::sim::mujoco::world::BODIES;
                (World::Mujoco(Box::new(world)), ground, robot)
            }
        };
        let mut sim = Self {
            setup: setup.clone(),
            quadruped: a1,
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
    pub fn set_joints(&mut self, q: &[f64; MOTORS], qd: &[f64; MOTORS]) -> Result<(), SimError> {
        let mut q_dof = [0.0; 12];
        let mut qd_dof = [0.0; 12];
        for (m, &d) in self.quadruped.motor_dofs.iter().enumerate() {
            q_dof[d] = q[m];
            qd_dof[d] = qd[m];
        }
        self.world.reset_joints(self.robot, &q_dof, &qd_dof)
    }

    /// Puts the robot back at the origin: base COM at (0, 0, base_height) with
    /// identity orientation and zero velocity, joints at `q`, still; cached
    /// contacts are dropped, so an episode does not depend on the last one.
    pub fn reset(&mut self, q: &[f64; MOTORS]) -> Result<(), SimError> {
        self.reset_with(q, true)
    }

    /// `reset`, optionally keeping the cached contacts: MetaGym's soft reset
    /// (resetBasePositionAndOrientation and resetJointState) leaves Bullet's
    /// contact manifolds in place, so the first substeps after it warm-start
    /// from the last episode's contacts. The history, when recorded, starts
    /// again from the reset state (motion_imitation clears it and records
    /// once; the torque it records is the last one applied).
    pub fn reset_with(&mut self, q: &[f64; MOTORS], clear_contacts: bool) -> Result<(), SimError> {
        self.reset_to(q, 0.0, [0.0; 6], clear_contacts)
    }

    /// `reset_with` from a perturbed start: the base turned by `yaw` about
    /// z and moving at `velocity` (linear, angular; world frame).
    pub fn reset_to(
        &mut self,
        q: &[f64; MOTORS],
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
    pub fn joints(&mut self) -> Result<([f64; MOTORS], [f64; MOTORS]), SimError> {
        self.world
            .joint_state(self.robot, &mut self.q_dof, &mut self.qd_dof)?;
        let q = std::array::from_fn(|m| self.q_dof[self.quadruped.motor_dofs[m]]);
        let qd = std::array::from_fn(|m| self.qd_dof[self.quadruped.motor_dofs[m]]);
        Ok((q, qd))
    }

    /// Applies torques (motor order) and takes one simulation substep.
    pub fn substep_torques(&mut self, tau: &[f64; MOTORS]) -> Result<(), SimError> {
        let mut tau_dof = [0.0; 12];
        for (m, &d) in self.quadruped.motor_dofs.iter().enumerate() {
            tau_dof[d] = tau[m];
        }
        self.world.set_joint_torques(self.robot, &tau_dof)?;
        self.world.step()?;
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
    pub fn control_step(&mut self, targets: &[f64; MOTORS]) -> Result<f64, SimError> {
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
    pub fn state(&mut self) -> Result<RobotState, SimError> {
        let base = self.world.base_state(self.robot)?;
        let (q, qd) = self.joints()?;
        let links = self.world.link_states(self.robot)?;
        let n = self.quadruped.model.links.len();
        let mut counts = [0i32; 32];
        let mut forces = [0f64; 32];
        self.world
            .contacts(self.robot, self.ground, &mut counts[..n], &mut forces[..n])?;
        let mut s = RobotState {
            time: self.world.time(),
            base,
            rpy: rpy_from_quaternion(base.orientation),
            q,
            qd,
            tau: self.last_tau,
            link_contacts: counts,
            ..Default::default()
        };
        for (f, &k) in self.quadruped.foot_links.iter().enumerate() {
            s.foot_contact[f] = counts[k] > 0;
            s.foot_position[f] = links[k - 1].position;
            s.foot_velocity[f] = links[k - 1].linear_velocity;
        }
        Ok(s)
    }
}
