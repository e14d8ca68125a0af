//! A Bullet world holding bodies built from `RobotModel`s: the data that
//! steps, kept apart from the static models.

use cxx::UniquePtr;

use super::bridge::ffi;
use super::engine::{EngineSettings, ImportOptions};
use super::error::SimError;
use super::mujoco::MassProperties;
use super::state::{BaseState, BodyId, LinkState};
use super::urdf::RobotModel;

pub struct BulletWorld {
    inner: UniquePtr<ffi::World>,
    settings: EngineSettings,
    steps: u64,
}

impl BulletWorld {
    pub fn new(settings: &EngineSettings) -> Result<Self, SimError> {
        settings.check().map_err(|source| SimError::Setting {
            what: "engine settings".into(),
            source,
        })?;
        let inner = ffi::new_world(&settings.to_ffi());
        Ok(Self {
            inner,
            settings: settings.clone(),
            steps: 0,
        })
    }

    pub fn settings(&self) -> &EngineSettings {
        &self.settings
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.settings.time_step
    }

    /// Builds a body at a base pose (URDF base frame; quaternion x y z w).
    pub fn add_body(
        &mut self,
        model: &RobotModel,
        options: &ImportOptions,
        base_xyz: [f64; 3],
        base_quat: [f64; 4],
    ) -> Result<BodyId, SimError> {
        let desc = model.body_desc(options, base_xyz, base_quat);
        Ok(BodyId(self.inner.pin_mut().add_body(&desc)?))
    }

    pub fn num_dofs(&self, body: BodyId) -> Result<usize, SimError> {
        Ok(self.inner.num_dofs(body.0)? as usize)
    }

    pub fn num_links(&self, body: BodyId) -> Result<usize, SimError> {
        Ok(self.inner.num_links(body.0)? as usize)
    }

    /// Mass, principal inertia and inertial frame of every link (base
    /// first), as Bullet built them.
    pub fn mass_properties(&self, body: BodyId) -> Result<Vec<MassProperties>, SimError> {
        let n = self.num_links(body)? + 1;
        let mut out = vec![0.0; 11 * n];
        self.inner.mass_properties(body.0, &mut out)?;
        Ok(out
            .chunks_exact(11)
            .map(|c| MassProperties {
                mass: c[0],
                inertia: [c[1], c[2], c[3]],
                frame_xyz: [c[4], c[5], c[6]],
                frame_quat: [c[7], c[8], c[9], c[10]],
            })
            .collect())
    }

    /// Joint torques for the next step, one per dof (checked finite by
    /// `World`).
    pub fn set_joint_torques(&mut self, body: BodyId, torques: &[f64]) -> Result<(), SimError> {
        Ok(self.inner.pin_mut().set_joint_torques(body.0, torques)?)
    }

    /// Advances one time step.
    pub fn step(&mut self) {
        self.inner.pin_mut().step();
        self.steps += 1;
    }

    pub fn base_state(&self, body: BodyId) -> Result<BaseState, SimError> {
        let mut out = [0.0; 13];
        self.inner.base_state(body.0, &mut out)?;
        Ok(BaseState {
            position: [out[0], out[1], out[2]],
            orientation: [out[3], out[4], out[5], out[6]],
            linear_velocity: [out[7], out[8], out[9]],
            angular_velocity: [out[10], out[11], out[12]],
        })
    }

    pub fn joint_state(&self, body: BodyId, q: &mut [f64], qd: &mut [f64]) -> Result<(), SimError> {
        Ok(self.inner.joint_state(body.0, q, qd)?)
    }

    /// States of all links (Bullet link order, base excluded).
    pub fn link_states(&self, body: BodyId) -> Result<Vec<LinkState>, SimError> {
        let n = self.num_links(body)?;
        let mut out = vec![0.0; 13 * n];
        self.inner.link_states(body.0, &mut out)?;
        Ok(out
            .chunks_exact(13)
            .map(|c| LinkState {
                position: [c[0], c[1], c[2]],
                orientation: [c[3], c[4], c[5], c[6]],
                linear_velocity: [c[7], c[8], c[9]],
                angular_velocity: [c[10], c[11], c[12]],
            })
            .collect())
    }

    /// Contact points and summed normal force of each model link of `body`
    /// (index 0: base, k: Bullet link k-1) against `other`.
    pub fn contacts(
        &self,
        body: BodyId,
        other: BodyId,
        counts: &mut [i32],
        normal_forces: &mut [f64],
    ) -> Result<(), SimError> {
        Ok(self
            .inner
            .contacts(body.0, other.0, counts, normal_forces)?)
    }

    /// Resets the base's centre-of-mass pose (quat x y z w) and velocity, as
    /// pybullet's resetBasePositionAndOrientation does.
    pub fn reset_base(
        &mut self,
        body: BodyId,
        pose: [f64; 7],
        velocity: [f64; 6],
    ) -> Result<(), SimError> {
        Ok(self.inner.pin_mut().reset_base(body.0, &pose, &velocity)?)
    }

    pub fn reset_joints(&mut self, body: BodyId, q: &[f64], qd: &[f64]) -> Result<(), SimError> {
        Ok(self.inner.pin_mut().reset_joints(body.0, q, qd)?)
    }

    /// Forgets cached contacts of a body, so that warm-starting begins afresh.
    pub fn clear_contacts(&mut self, body: BodyId) -> Result<(), SimError> {
        Ok(self.inner.pin_mut().clear_contacts(body.0)?)
    }
}
