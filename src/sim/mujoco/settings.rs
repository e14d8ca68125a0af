//! MuJoCo's settings, each a named value with MuJoCo 2.2.2's default beside
//! it (the MJCF reference, `<option>`, `<geom>` and `<joint>`).
//!
//! The world's time step and gravity are `engine.time_step` and
//! `engine.gravity` of the setup in either engine (one quantity, named
//! once). Every other `engine` and `import` setting is Bullet's and has no
//! MuJoCo equivalent; `experiments/sim/mujoco.yaml` lists them and what the
//! MuJoCo world does instead.

use crate::check::ConfigError;
use serde::{Deserialize, Serialize};

/// `<option integrator>`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Integrator {
    Euler,
    Rk4,
    Implicit,
}

/// `<option cone>`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Cone {
    Pyramidal,
    Elliptic,
}

/// `<option solver>`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Solver {
    Pgs,
    Cg,
    Newton,
}

/// How the friction of a robot geom and the ground combine.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FrictionCombination {
    /// Bullet's rule (btManifoldResult::calculateCombinedFriction): the
    /// product, at most 10. Written as one explicit `<pair>` per robot geom
    /// and the ground, so that MuJoCo uses exactly that coefficient.
    Product,
    /// MuJoCo's own rule: the larger of the two geoms' frictions.
    Max,
}

/// The MuJoCo world's own settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MujocoSettings {
    /// `<option integrator>`. MuJoCo: euler (semi-implicit, as Bullet's).
    pub integrator: Integrator,
    /// `<option cone>`. MuJoCo: pyramidal.
    pub cone: Cone,
    /// `<option solver>`. MuJoCo: newton.
    pub solver: Solver,
    /// `<option iterations>`. MuJoCo: 100 (Bullet's PGS iterations are
    /// another algorithm's count: no equivalent).
    pub iterations: i32,
    /// `<option tolerance>`. MuJoCo: 1e-8.
    pub tolerance: f64,
    /// `<option noslip_iterations>`. MuJoCo: 0.
    pub noslip_iterations: i32,
    /// `<option impratio>`. MuJoCo: 1.
    pub impratio: f64,
    /// Contact `solref` (time constant, damping ratio). MuJoCo: [0.02, 1].
    pub contact_solref: [f64; 2],
    /// Contact `solimp`. MuJoCo: [0.9, 0.95, 0.001, 0.5, 2].
    pub contact_solimp: [f64; 5],
    /// Contact `condim`. MuJoCo: 3 (sliding friction only, as Bullet with
    /// zero rolling and spinning friction).
    pub condim: i32,
    /// Contact `margin`, m. MuJoCo: 0.
    pub margin: f64,
    /// Friction of a robot geom on the ground. MuJoCo: max.
    pub friction_combination: FrictionCombination,
    /// Joint-limit `solreflimit`. MuJoCo: [0.02, 1].
    pub limit_solref: [f64; 2],
    /// Joint-limit `solimplimit`. MuJoCo: [0.9, 0.95, 0.001, 0.5, 2].
    pub limit_solimp: [f64; 5],
    /// Joint `armature`, kg m^2. MuJoCo: 0 (Bullet has none).
    pub armature: f64,
}

impl Default for MujocoSettings {
    /// MuJoCo 2.2.2's defaults throughout.
    fn default() -> Self {
        Self {
            integrator: Integrator::Euler,
            cone: Cone::Pyramidal,
            solver: Solver::Newton,
            iterations: 100,
            tolerance: 1e-8,
            noslip_iterations: 0,
            impratio: 1.0,
            contact_solref: [0.02, 1.0],
            contact_solimp: [0.9, 0.95, 0.001, 0.5, 2.0],
            condim: 3,
            margin: 0.0,
            friction_combination: FrictionCombination::Max,
            limit_solref: [0.02, 1.0],
            limit_solimp: [0.9, 0.95, 0.001, 0.5, 2.0],
            armature: 0.0,
        }
    }
}

impl MujocoSettings {
    /// Values MuJoCo's compiler would accept but that make no world.
    pub fn check(&self) -> Result<(), ConfigError> {
        let err =
            |key: &str, message: String| Err(ConfigError::new(format!("mujoco.{key}"), message));
        for (key, v) in [("iterations", self.iterations)] {
            if v < 1 {
                return err(key, format!("mujoco.{key} must be >= 1, got {v}"));
            }
        }
        if self.noslip_iterations < 0 {
            return err(
                "noslip_iterations",
                format!(
                    "mujoco.noslip_iterations must be >= 0, got {}",
                    self.noslip_iterations
                ),
            );
        }
        if ![1, 3, 4, 6].contains(&self.condim) {
            return err(
                "condim",
                format!("mujoco.condim must be 1, 3, 4 or 6, got {}", self.condim),
            );
        }
        let finite = [
            ("tolerance", self.tolerance),
            ("impratio", self.impratio),
            ("margin", self.margin),
            ("armature", self.armature),
        ];
        for (key, v) in finite {
            if !(v.is_finite() && v >= 0.0) {
                return err(
                    key,
                    format!("mujoco.{key} must be finite and >= 0, got {v}"),
                );
            }
        }
        let arrays: [(&str, &[f64]); 4] = [
            ("contact_solref", &self.contact_solref),
            ("contact_solimp", &self.contact_solimp),
            ("limit_solref", &self.limit_solref),
            ("limit_solimp", &self.limit_solimp),
        ];
        for (key, v) in arrays {
            if v.iter().any(|x| !x.is_finite()) {
                return err(key, format!("mujoco.{key} must be finite, got {v:?}"));
            }
        }
        Ok(())
    }
}
