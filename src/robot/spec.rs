//! A quadruped is a URDF and one YAML file (`assets/<robot>/robot.yaml`):
//! which joints are the motors and in what order, which links are the feet,
//! the standing pose, the PD, the start height and the FTG's nominal feet.
//! What the URDF already says (leg geometry, the base's centre of mass) is
//! read from it (`Quadruped::new`), not repeated here.

use crate::check::ConfigError;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::pd::PdConfig;
use crate::sim::SimError;

use super::{LEGS, MOTORS};

/// The robot spec file of the A1, the default robot.
pub const A1_SPEC: &str = "assets/a1/robot.yaml";

/// The specs under `assets/`, embedded like the URDFs they name, so that a
/// relative path to one works from any working directory.
pub const BUNDLED_SPECS: [(&str, &str); 2] = [
    (A1_SPEC, include_str!("../../assets/a1/robot.yaml")),
    (
        "assets/aliengo/robot.yaml",
        include_str!("../../assets/aliengo/robot.yaml"),
    ),
];

/// One robot spec file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    pub name: String,
    /// The URDF, relative to the working directory (the bundled robots are
    /// also read from the binary).
    pub urdf: PathBuf,
    /// Motor joint names, motor order: FR, FL, RR, RL, each abduction, hip,
    /// knee.
    pub motors: [String; MOTORS],
    /// Foot links (the contact points the FTG places), FR, FL, RR, RL.
    pub feet: [String; LEGS],
    /// Standing pose, motor order, rad: the base of every action.
    pub default_pose: [f64; MOTORS],
    pub motor: PdConfig,
    /// Start height of the base, m.
    pub start_height: f64,
    /// The FTG's nominal foot positions from the base's centre of mass, m.
    pub nominal_feet: [[f64; 3]; LEGS],
}

impl RobotSpec {
    /// Reads a spec; a relative path to a bundled spec that does not exist
    /// from the working directory is read from the binary.
    pub fn from_file(path: &Path) -> Result<Self, SimError> {
        let what = format!("robot spec {}", path.display());
        let text = crate::io::read_or_bundled(path, &BUNDLED_SPECS, crate::io::MAX_YAML_BYTES)
            .map_err(|e| SimError::Invalid {
                what: what.clone(),
                message: e.to_string(),
            })?;
        crate::io::check_yaml_depth(&text).map_err(|e| SimError::Invalid {
            what: what.clone(),
            message: e.0,
        })?;
        Self::from_yaml(&text, &what)
    }

    /// Parses spec text; `what` names it in errors.
    pub fn from_yaml(text: &str, what: &str) -> Result<Self, SimError> {
        let invalid = |message: String| SimError::Invalid {
            what: what.to_string(),
            message,
        };
        let spec: Self = serde_yaml_ng::from_str(text).map_err(|e| invalid(e.to_string()))?;
        spec.check().map_err(|source| SimError::Setting {
            what: what.to_string(),
            source,
        })?;
        Ok(spec)
    }

    /// The A1's spec (bundled).
    pub fn a1() -> Self {
        Self::from_file(Path::new(A1_SPEC)).expect("the bundled A1 spec is valid")
    }

    pub fn check(&self) -> Result<(), ConfigError> {
        let mut numbers = self
            .default_pose
            .iter()
            .chain(self.nominal_feet.iter().flatten());
        if let Some(v) = numbers.find(|v| !v.is_finite()) {
            return Err(ConfigError::new(
                "default_pose",
                format!("default_pose and nominal_feet must be finite, got {v}"),
            ));
        }
        self.motor.check()?;
        if !(self.start_height.is_finite() && self.start_height > 0.0) {
            return Err(ConfigError::new(
                "start_height",
                format!(
                    "start_height must be finite and > 0, got {}",
                    self.start_height
                ),
            ));
        }
        let mut names: Vec<&String> = self.motors.iter().chain(&self.feet).collect();
        names.sort();
        if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
            return Err(ConfigError::new(
                "motors",
                format!("'{}' is named twice in motors and feet", w[0]),
            ));
        }
        Ok(())
    }
}
