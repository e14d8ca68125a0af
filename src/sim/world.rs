//! A world that steps: Bullet's (the paper's engine) or MuJoCo's (the
//! second engine), behind one set of calls in gaitlab's conventions.

use super::bullet::BulletWorld;
use super::error::SimError;
use super::mujoco::MujocoWorld;
use super::state::{BaseState, BodyId, LinkState};

/// A world: the ground and bodies in one engine.
pub enum World {
    Bullet(BulletWorld),
    Mujoco(Box<MujocoWorld>),
}

impl World {
    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        match self {
            World::Bullet(w) => w.time(),
            World::Mujoco(w) => w.time(),
        }
    }

    /// Which engine: "bullet" or "mujoco".
    pub fn engine_name(&self) -> &'static str {
        match self {
            World::Bullet(_) => "bullet",
            World::Mujoco(_) => "mujoco",
        }
    }

    pub fn num_dofs(&self, body: BodyId) -> Result<usize, SimError> {
        match self {
            World::Bullet(w) => w.num_dofs(body),
            World::Mujoco(w) => w.check_body(body).map(|_| w.num_dofs()),
        }
    }

    pub fn num_links(&self, body: BodyId) -> Result<usize, SimError> {
        match self {
            World::Bullet(w) => w.num_links(body),
            World::Mujoco(w) => w.check_body(body).map(|_| w.num_links()),
        }
    }

    /// Joint torques for the next step, one per dof. NaN or infinity is an
    /// error, never passed to the engine.
    pub fn set_joint_torques(&mut self, body: BodyId, torques: &[f64]) -> Result<(), SimError> {
        if torques.iter().any(|t| !t.is_finite()) {
            return Err(SimError::NonFinite {
                what: "joint torque".into(),
                time: self.time(),
                values: torques.to_vec(),
            });
        }
        match self {
            World::Bullet(w) => w.set_joint_torques(body, torques),
            World::Mujoco(w) => {
                w.check_body(body)?;
                w.set_joint_torques(torques)
            }
        }
    }

    /// Advances one time step.
    pub fn step(&mut self) -> Result<(), SimError> {
        match self {
            World::Bullet(w) => {
                w.step();
                Ok(())
            }
            World::Mujoco(w) => w.step(),
        }
    }

    pub fn base_state(&self, body: BodyId) -> Result<BaseState, SimError> {
        match self {
            World::Bullet(w) => w.base_state(body),
            World::Mujoco(w) => w.check_body(body).and_then(|_| w.base_state()),
        }
    }

    pub fn joint_state(&self, body: BodyId, q: &mut [f64], qd: &mut [f64]) -> Result<(), SimError> {
        match self {
            World::Bullet(w) => w.joint_state(body, q, qd),
            World::Mujoco(w) => {
                w.check_body(body)?;
                w.joint_state(q, qd);
                Ok(())
            }
        }
    }

    /// States of all links (model order, base excluded).
    pub fn link_states(&self, body: BodyId) -> Result<Vec<LinkState>, SimError> {
        match self {
            World::Bullet(w) => w.link_states(body),
            World::Mujoco(w) => w.check_body(body).and_then(|_| w.link_states()),
        }
    }

    /// Contact points and summed normal force of each model link of `body`
    /// (index 0: base, k: link k-1) against `other`.
    pub fn contacts(
        &self,
        body: BodyId,
        other: BodyId,
        counts: &mut [i32],
        normal_forces: &mut [f64],
    ) -> Result<(), SimError> {
        match self {
            World::Bullet(w) => w.contacts(body, other, counts, normal_forces),
            World::Mujoco(w) => {
                w.check_body(body)?;
                w.check_body(other)?;
                w.contacts(counts, normal_forces);
                Ok(())
            }
        }
    }

    /// Resets the base's centre-of-mass pose (quat x y z w) and velocity, as
    /// pybullet's resetBasePositionAndOrientation does.
    pub fn reset_base(
        &mut self,
        body: BodyId,
        pose: [f64; 7],
        velocity: [f64; 6],
    ) -> Result<(), SimError> {
        if pose.iter().chain(velocity.iter()).any(|v| !v.is_finite()) {
            return Err(SimError::NonFinite {
                what: "base reset".into(),
                time: self.time(),
                values: pose.iter().chain(velocity.iter()).copied().collect(),
            });
        }
        match self {
            World::Bullet(w) => w.reset_base(body, pose, velocity),
            World::Mujoco(w) => w
                .check_body(body)
                .and_then(|_| w.reset_base(pose, velocity)),
        }
    }

    pub fn reset_joints(&mut self, body: BodyId, q: &[f64], qd: &[f64]) -> Result<(), SimError> {
        if q.iter().chain(qd.iter()).any(|v| !v.is_finite()) {
            return Err(SimError::NonFinite {
                what: "joint reset".into(),
                time: self.time(),
                values: q.iter().chain(qd.iter()).copied().collect(),
            });
        }
        match self {
            World::Bullet(w) => w.reset_joints(body, q, qd),
            World::Mujoco(w) => w.check_body(body).and_then(|_| w.reset_joints(q, qd)),
        }
    }

    /// Forgets what a body's contacts carry into the next step (Bullet's
    /// cached manifolds; MuJoCo's solver warm start), so that warm-starting
    /// begins afresh.
    pub fn clear_contacts(&mut self, body: BodyId) -> Result<(), SimError> {
        match self {
            World::Bullet(w) => w.clear_contacts(body),
            World::Mujoco(w) => w.check_body(body).and_then(|_| w.clear_contacts()),
        }
    }
}
