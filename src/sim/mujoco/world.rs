//! A MuJoCo world holding the ground and one robot, compiled from the MJCF
//! that `mjcf.rs` writes: the data that steps, read back in gaitlab's
//! conventions (`BaseState`: the base's centre-of-mass frame, as pybullet
//! reports it; `LinkState`: URDF link frames with COM velocities).

use cxx::UniquePtr;
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

use super::bridge::ffi;
use super::mjcf::{motor_name, MassProperties, Scene};
use crate::sim::bridge::ffi::JointKind;
use crate::sim::error::SimError;
use crate::sim::state::{BaseState, BodyId, LinkState};
use crate::sim::RobotModel;

/// mjtObj values (mjmodel.h of MuJoCo 2.2.2) the shim's name lookup takes.
const OBJ_BODY: i32 = 1;
const OBJ_JOINT: i32 = 3;
const OBJ_ACTUATOR: i32 = 18;

/// The ground's and the robot's `BodyId`, in the order a Bullet world adds
/// them.
pub const GROUND: BodyId = BodyId(0);
pub const ROBOT: BodyId = BodyId(1);
pub const BODIES: [BodyId; 2] = [GROUND, ROBOT];

fn shim(e: cxx::Exception) -> SimError {
    SimError::Mujoco(e.what().to_string())
}

fn quat_xyzw(wxyz: &[f64]) -> [f64; 4] {
    [wxyz[1], wxyz[2], wxyz[3], wxyz[0]]
}

pub struct MujocoWorld {
    inner: UniquePtr<ffi::MujocoWorld>,
    mjcf: String,
    time_step: f64,
    steps: u64,
    nbody: usize,
    /// MuJoCo body id of each robot link, model order.
    link_bodies: Vec<usize>,
    /// Robot link of each MuJoCo body (`None`: the world, the ground).
    body_links: Vec<Option<usize>>,
    /// MuJoCo body of each geom.
    geom_bodies: Vec<usize>,
    /// qpos and dof address of each movable joint, gaitlab dof order.
    joint_qpos: Vec<usize>,
    joint_dof: Vec<usize>,
    /// Actuator of each dof.
    actuators: Vec<usize>,
    /// The base's inertial frame in its URDF frame.
    base_inertial: (Vector3<f64>, UnitQuaternion<f64>),
    qpos: Vec<f64>,
    qvel: Vec<f64>,
    ctrl: Vec<f64>,
}

/// MuJoCo's version string (the library gaitlab links).
pub fn version() -> String {
    ffi::mujoco_version()
}

impl MujocoWorld {
    /// Compiles the scene; MuJoCo's compiler message is the error.
    pub fn new(scene: &Scene) -> Result<Self, SimError> {
        let mjcf = scene.mjcf();
        let inner = ffi::new_mujoco_world(&mjcf).map_err(shim)?;
        let mut sizes = [0i32; 5];
        inner.sizes(&mut sizes).map_err(shim)?;
        let [nq, nv, nu, nbody, ngeom] = sizes.map(|v| v as usize);
        let robot = scene.robot;
        let id = |kind: i32, name: &str| -> Result<usize, SimError> {
            let i = inner.name_id(kind, name);
            usize::try_from(i)
                .map_err(|_| SimError::Mujoco(format!("the compiled model has no '{name}'")))
        };
        let link_bodies = robot
            .links
            .iter()
            .map(|l| id(OBJ_BODY, &l.name))
            .collect::<Result<Vec<_>, _>>()?;
        let mut body_links = vec![None; nbody];
        for (l, &b) in link_bodies.iter().enumerate() {
            body_links[b] = Some(l);
        }
        let mut geom_bodies = vec![0i32; ngeom];
        inner.geom_bodies(&mut geom_bodies).map_err(shim)?;
        let (mut joint_qpos, mut joint_dof, mut actuators) = (vec![], vec![], vec![]);
        for link in robot.links.iter().skip(1) {
            if link.desc.joint == JointKind::Fixed {
                continue;
            }
            let name = link.joint_name.as_deref().unwrap_or(&link.name);
            let mut adr = [0i32; 2];
            inner
                .joint_address(id(OBJ_JOINT, name)? as i32, &mut adr)
                .map_err(shim)?;
            joint_qpos.push(adr[0] as usize);
            joint_dof.push(adr[1] as usize);
            actuators.push(id(OBJ_ACTUATOR, &motor_name(name))?);
        }
        let m = &scene.mass[0];
        let [x, y, z, w] = m.frame_quat;
        let base_inertial = (
            Vector3::from(m.frame_xyz),
            UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z)),
        );
        let mut world = Self {
            inner,
            mjcf,
            time_step: scene.time_step,
            steps: 0,
            nbody,
            link_bodies,
            body_links,
            geom_bodies: geom_bodies.iter().map(|&b| b as usize).collect(),
            joint_qpos,
            joint_dof,
            actuators,
            base_inertial,
            qpos: vec![0.0; nq],
            qvel: vec![0.0; nv],
            ctrl: vec![0.0; nu],
        };
        world.read_state()?;
        Ok(world)
    }

    /// The MJCF text the world was compiled from.
    pub fn mjcf(&self) -> &str {
        &self.mjcf
    }

    pub fn time(&self) -> f64 {
        self.steps as f64 * self.time_step
    }

    pub fn num_dofs(&self) -> usize {
        self.joint_dof.len()
    }

    pub fn num_links(&self) -> usize {
        self.link_bodies.len() - 1
    }

    fn read_state(&mut self) -> Result<(), SimError> {
        self.inner.qpos(&mut self.qpos).map_err(shim)?;
        self.inner.qvel(&mut self.qvel).map_err(shim)
    }

    fn write_state(&mut self, clear_warmstart: bool) -> Result<(), SimError> {
        self.inner
            .pin_mut()
            .set_state(&self.qpos, &self.qvel, clear_warmstart)
            .map_err(shim)
    }

    /// Motor torques for the next steps, one per dof (through the motors,
    /// gear 1).
    pub fn set_joint_torques(&mut self, torques: &[f64]) -> Result<(), SimError> {
        for (&a, &t) in self.actuators.iter().zip(torques) {
            self.ctrl[a] = t;
        }
        self.inner.pin_mut().set_ctrl(&self.ctrl).map_err(shim)
    }

    /// One mj_step.
    pub fn step(&mut self) -> Result<(), SimError> {
        self.inner.pin_mut().step();
        self.steps += 1;
        self.read_state()
    }

    pub fn joint_state(&self, q: &mut [f64], qd: &mut [f64]) {
        for (k, (&a, &d)) in self.joint_qpos.iter().zip(&self.joint_dof).enumerate() {
            q[k] = self.qpos[a];
            qd[k] = self.qvel[d];
        }
    }

    fn body_states(&self) -> Result<Vec<f64>, SimError> {
        let mut out = vec![0.0; 20 * self.nbody];
        self.inner.body_states(&mut out).map_err(shim)?;
        Ok(out)
    }

    /// The base's centre-of-mass frame and its velocity, world frame.
    pub fn base_state(&self) -> Result<BaseState, SimError> {
        let all = self.body_states()?;
        let b = &all[20 * self.link_bodies[0]..][..20];
        Ok(BaseState {
            position: [b[7], b[8], b[9]],
            orientation: quat_xyzw(&b[10..14]),
            linear_velocity: [b[17], b[18], b[19]],
            angular_velocity: [b[14], b[15], b[16]],
        })
    }

    /// Every link but the base: URDF link frame, COM velocity.
    pub fn link_states(&self) -> Result<Vec<LinkState>, SimError> {
        let all = self.body_states()?;
        Ok(self.link_bodies[1..]
            .iter()
            .map(|&body| {
                let b = &all[20 * body..][..20];
                LinkState {
                    position: [b[0], b[1], b[2]],
                    orientation: quat_xyzw(&b[3..7]),
                    linear_velocity: [b[17], b[18], b[19]],
                    angular_velocity: [b[14], b[15], b[16]],
                }
            })
            .collect())
    }

    /// Contacts of the last step between the robot's links and the ground:
    /// per model link the number of contacts and the summed normal force.
    pub fn contacts(&self, counts: &mut [i32], normal_forces: &mut [f64]) {
        counts.iter_mut().for_each(|c| *c = 0);
        normal_forces.iter_mut().for_each(|f| *f = 0.0);
        for c in self.inner.contacts().chunks_exact(4) {
            let links = [c[0], c[1]].map(|g| self.body_links[self.geom_bodies[g as usize]]);
            let link = match links {
                [Some(l), None] | [None, Some(l)] => l,
                _ => continue,
            };
            if link < counts.len() {
                counts[link] += 1;
                normal_forces[link] += c[3];
            }
        }
    }

    /// Sets the base's centre-of-mass pose (quaternion x y z w) and its
    /// velocity (linear, angular; world frame), as a Bullet reset does:
    /// the free joint holds the URDF base frame, its linear velocity that
    /// frame's origin's (world frame), its angular velocity in the body
    /// frame (MuJoCo's convention).
    pub fn reset_base(&mut self, pose: [f64; 7], velocity: [f64; 6]) -> Result<(), SimError> {
        let [px, py, pz, x, y, z, w] = pose;
        let com_rot = UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z));
        let (offset, inertial_rot) = self.base_inertial;
        let rot = com_rot * inertial_rot.inverse();
        let lever = rot * offset;
        let origin = Vector3::new(px, py, pz) - lever;
        let omega = Vector3::new(velocity[3], velocity[4], velocity[5]);
        let v = Vector3::new(velocity[0], velocity[1], velocity[2]) - omega.cross(&lever);
        let omega_local = rot.inverse() * omega;
        let q = rot.quaternion();
        self.qpos[..7].copy_from_slice(&[origin.x, origin.y, origin.z, q.w, q.i, q.j, q.k]);
        self.qvel[..6].copy_from_slice(&[
            v.x,
            v.y,
            v.z,
            omega_local.x,
            omega_local.y,
            omega_local.z,
        ]);
        self.write_state(false)
    }

    pub fn reset_joints(&mut self, q: &[f64], qd: &[f64]) -> Result<(), SimError> {
        for (k, (&a, &d)) in self.joint_qpos.iter().zip(&self.joint_dof).enumerate() {
            self.qpos[a] = q[k];
            self.qvel[d] = qd[k];
        }
        self.write_state(false)
    }

    /// MuJoCo keeps no contacts between steps; what carries over is the
    /// solver's warm start (qacc_warmstart), dropped here.
    pub fn clear_contacts(&mut self) -> Result<(), SimError> {
        self.write_state(true)
    }

    /// A MuJoCo world holds two bodies: `body` must be the ground or the
    /// robot.
    pub fn check_body(&self, body: BodyId) -> Result<(), SimError> {
        if body == GROUND || body == ROBOT {
            Ok(())
        } else {
            Err(SimError::Mujoco(format!(
                "body {} does not exist (a MuJoCo world holds the ground, 0, and the robot, 1)",
                body.0
            )))
        }
    }
}

/// The robot's mass properties as Bullet builds them from `model` and
/// `options` (pybullet's inertia rule: from the collision shapes' bounding
/// box unless URDF_USE_INERTIA_FROM_FILE), read from a Bullet world built
/// for the purpose.
pub fn bullet_mass_properties(
    model: &RobotModel,
    options: &crate::sim::ImportOptions,
) -> Result<Vec<MassProperties>, SimError> {
    let mut bullet = crate::sim::BulletWorld::new(&crate::sim::EngineSettings::default())?;
    let body = bullet.add_body(model, options, [0.0; 3], [0.0, 0.0, 0.0, 1.0])?;
    bullet.mass_properties(body)
}
