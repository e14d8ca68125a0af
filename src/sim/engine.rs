//! Engine settings, each a named value with pybullet's default beside it.
//!
//! Sources: bullet3 `examples/SharedMemory/PhysicsServerCommandProcessor.cpp`
//! (`createEmptyDynamicsWorld`), `examples/Importers/ImportURDFDemo/`
//! (`URDF2Bullet.cpp`, `BulletUrdfImporter.cpp`), `btContactSolverInfo.h`,
//! `btMultiBody.cpp`, and `pybullet_data/plane.urdf`.
//!
//! Where Bullet holds a default as a single-precision literal (`0.04f` in
//! btMultiBody's constructor, `-.04f` and `0.2f` in btContactSolverInfo) and
//! pybullet never overwrites it, the default here is that float widened to
//! f64 (`0.04f32 as f64` = 0.03999999910593033), so that a world left at its
//! defaults is pybullet's world bit for bit.

use crate::check::ConfigError;
use serde::{Deserialize, Serialize};

use super::bridge::ffi;

/// World-level settings of the Bullet multibody world.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EngineSettings {
    /// Simulation step, s. pybullet: 1/240. The paper (ETG-RL): 0.002.
    pub time_step: f64,
    /// Gravity, m/s^2. pybullet: 0 until `setGravity`; MetaGym / ETG-RL:
    /// (0, 0, -10); ETG-RL train.py's dynamic_param: (0.414, 0.099, -10.596).
    /// Departure: we default to -9.81 so that no script forgets it.
    pub gravity: [f64; 3],
    /// Solver iterations. pybullet: 50. ETG-RL: int(300 / 13) = 23.
    pub solver_iterations: i32,
    /// Joint (non-contact) ERP. pybullet: 0.2 (btContactSolverInfo default).
    pub erp: f64,
    /// Contact ERP (`m_erp2`). pybullet: 0.08.
    pub contact_erp: f64,
    /// Friction ERP. pybullet: 0.2.
    pub friction_erp: f64,
    /// Global CFM. pybullet: 0.
    pub global_cfm: f64,
    /// Split impulse position correction. pybullet: on.
    pub split_impulse: bool,
    /// Penetration beyond which split impulse is used. pybullet: -0.04f
    /// (btContactSolverInfo; pybullet does not set it).
    pub split_impulse_penetration_threshold: f64,
    /// Allowed penetration, m. pybullet: 1e-5.
    pub linear_slop: f64,
    /// Warm-starting factor. pybullet: 0.1.
    pub warmstarting_factor: f64,
    /// Restitution velocity threshold, m/s. pybullet: 0.2f
    /// (btContactSolverInfo; pybullet does not set it).
    pub restitution_velocity_threshold: f64,
    /// Solver stops early below this squared residual. pybullet: 1e-7.
    pub least_squares_residual_threshold: f64,
    /// Contact breaking threshold, m (Bullet global). pybullet: 0.02.
    pub contact_breaking_threshold: f64,
    /// Broadphase AABB margin `gDbvtMargin`, m (Bullet global). pybullet: 0.
    pub broadphase_margin: f64,
    /// Implicit cone friction (off: Bullet's
    /// SOLVER_DISABLE_IMPLICIT_CONE_FRICTION, two independent friction rows
    /// per contact, a pyramid). pybullet: on (`enableConeFriction` 1);
    /// MetaGym: off (`setPhysicsEngineParameter(enableConeFriction=0)` at
    /// every reset).
    pub cone_friction: bool,
}

/// A Bullet default held as a single-precision literal, widened to f64.
const fn f32_default(v: f32) -> f64 {
    v as f64
}

impl Default for EngineSettings {
    fn default() -> Self {
        Self {
            time_step: 1.0 / 240.0,
            gravity: [0.0, 0.0, -9.81],
            solver_iterations: 50,
            erp: 0.2,
            contact_erp: 0.08,
            friction_erp: 0.2,
            global_cfm: 0.0,
            split_impulse: true,
            split_impulse_penetration_threshold: f32_default(-0.04),
            linear_slop: 1e-5,
            warmstarting_factor: 0.1,
            restitution_velocity_threshold: f32_default(0.2),
            least_squares_residual_threshold: 1e-7,
            contact_breaking_threshold: 0.02,
            broadphase_margin: 0.0,
            cone_friction: true,
        }
    }
}

/// The longest physics step accepted, s (Bullet's default: 1/240).
pub const MAX_TIME_STEP: f64 = 0.1;

impl EngineSettings {
    pub(crate) fn to_ffi(&self) -> ffi::EngineSettings {
        ffi::EngineSettings {
            time_step: self.time_step,
            gravity: self.gravity,
            solver_iterations: self.solver_iterations,
            erp: self.erp,
            contact_erp: self.contact_erp,
            friction_erp: self.friction_erp,
            global_cfm: self.global_cfm,
            split_impulse: self.split_impulse,
            split_impulse_penetration_threshold: self.split_impulse_penetration_threshold,
            linear_slop: self.linear_slop,
            warmstarting_factor: self.warmstarting_factor,
            restitution_velocity_threshold: self.restitution_velocity_threshold,
            least_squares_residual_threshold: self.least_squares_residual_threshold,
            contact_breaking_threshold: self.contact_breaking_threshold,
            broadphase_margin: self.broadphase_margin,
            cone_friction: self.cone_friction,
        }
    }

    /// Checks values that would make Bullet misbehave rather than fail.
    pub fn check(&self) -> Result<(), ConfigError> {
        // Bullet's default is 1/240 s; a step of 0.1 s or more is no longer
        // a simulation of a legged robot (its contacts and PD blow up).
        if !(self.time_step.is_finite() && self.time_step > 0.0 && self.time_step <= MAX_TIME_STEP)
        {
            return Err(ConfigError::new(
                "engine.time_step",
                format!(
                    "engine.time_step must be in (0, {MAX_TIME_STEP}] s, got {}",
                    self.time_step
                ),
            ));
        }
        if self.solver_iterations < 1 {
            return Err(ConfigError::new(
                "engine.solver_iterations",
                format!(
                    "engine.solver_iterations must be >= 1, got {}",
                    self.solver_iterations
                ),
            ));
        }
        if self.gravity.iter().any(|g| !g.is_finite()) {
            return Err(ConfigError::new(
                "engine.gravity",
                format!("engine.gravity must be finite, got {:?}", self.gravity),
            ));
        }
        Ok(())
    }
}

/// How a URDF becomes a btMultiBody: pybullet's `loadURDF` flags and the
/// btMultiBody properties it leaves at Bullet's defaults.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ImportOptions {
    /// Collisions between links of one body. pybullet: off without
    /// URDF_USE_SELF_COLLISION (motion_imitation turns it on).
    pub self_collision: bool,
    /// Diagonal inertia from the URDF tensor (URDF_USE_INERTIA_FROM_FILE).
    /// pybullet: off, inertia from the collision shapes' bounding box.
    pub inertia_from_file: bool,
    /// Cylinders as implicit btCylinderShapeZ (URDF_USE_IMPLICIT_CYLINDER).
    /// pybullet: off, a convex hull.
    pub implicit_cylinder: bool,
    /// Sides of the cylinder's convex hull. pybullet: 32.
    pub cylinder_hull_segments: i32,
    /// Collision margin of every shape, m. pybullet: 0.001.
    pub collision_margin: f64,
    /// btMultiBody linear damping. pybullet: 0.04f (btMultiBody's
    /// constructor) = 0.03999999910593033. MetaGym: 0 (motion_imitation's
    /// `_RemoveDefaultJointDamping` passes joint indices as body ids, so
    /// bodies 0 and 1, the ground and the robot, get damping 0).
    pub linear_damping: f64,
    /// btMultiBody angular damping. pybullet: 0.04f. MetaGym: 0.
    pub angular_damping: f64,
    /// btMultiBody max applied impulse. pybullet: 1000.
    pub max_applied_impulse: f64,
    /// btMultiBody max joint velocity, rad/s. pybullet: 100.
    pub max_coordinate_velocity: f64,
    /// Add pybullet's default joint motors, switched off (max impulse 0), as
    /// solver rows. They apply nothing but change the order in which the
    /// solver visits joint-limit rows; with them the cross-check agrees to
    /// round-off when limits engage. pybullet: present (createJointMotors).
    pub disabled_motor_rows: bool,
    /// Let the broadphase pair links of the same body when self-collision
    /// is off (the dispatcher then rejects the pairs). pybullet: yes. Off
    /// saves broadphase work; pair bookkeeping order then differs from
    /// pybullet's, which changes the contact solve order (round-off).
    pub broadphase_self_pairs: bool,
}

impl Default for ImportOptions {
    fn default() -> Self {
        Self {
            self_collision: false,
            inertia_from_file: false,
            implicit_cylinder: false,
            cylinder_hull_segments: 32,
            collision_margin: 0.001,
            linear_damping: f32_default(0.04),
            angular_damping: f32_default(0.04),
            max_applied_impulse: 1000.0,
            max_coordinate_velocity: 100.0,
            disabled_motor_rows: true,
            broadphase_self_pairs: true,
        }
    }
}

/// Which of pybullet_data's grounds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GroundShape {
    /// `plane.urdf`: a static box whose top face is z = 0 (pybullet's
    /// examples, the cross-check's plain-pybullet world).
    Box,
    /// `plane_implicit.urdf`: a btStaticPlaneShape, normal +z, constant 0
    /// (what MetaGym loads).
    Plane,
}

/// The ground: a fixed-base body loaded first (body 0), as pybullet_data's
/// `plane.urdf` or `plane_implicit.urdf`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GroundSettings {
    /// Box or static plane. pybullet examples: box (plane.urdf); MetaGym:
    /// plane (plane_implicit.urdf).
    pub shape: GroundShape,
    /// Lateral friction. plane.urdf: 1; plane_implicit.urdf: 0.9; MetaGym
    /// sets 5 after loading.
    pub lateral_friction: f64,
    /// Box size, m (box only). plane.urdf: 200 x 200 x 10.
    pub size: [f64; 3],
}

impl Default for GroundSettings {
    fn default() -> Self {
        Self {
            shape: GroundShape::Box,
            lateral_friction: 1.0,
            size: [200.0, 200.0, 10.0],
        }
    }
}
