//! The simulation setup: everything that builds a world (engine, ground,
//! the robot's import and dynamics, the start), as one YAML mapping or a
//! named profile under `experiments/sim/`.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use serde_yaml_ng::{Mapping, Value};

use super::pd::PdConfig;
use super::spec::{RobotSpec, A1_SPEC};
use super::MOTORS;
use crate::check::ConfigError;
use crate::sim::{
    EngineSettings, GroundSettings, GroundShape, ImportOptions, MujocoSettings, SimError,
};

/// The settings that are the robot's: a settings mapping that leaves one
/// out gets the robot spec's value (`SimSetup::from_value`).
const ROBOT_KEYS: [&str; 4] = ["urdf", "motor", "base_height", "initial_pose"];

/// Everything that sets up a simulation: the world (engine, ground, the
/// robot's import and dynamics) and the robot in it. One YAML file of this
/// shape is read by gaitlab and by the pybullet replay
/// (`tests/pybullet/replay.py`), so the two sides cannot drift apart.
///
/// `robot` names the robot spec; `urdf`, `motor`, `base_height` and
/// `initial_pose`, when a settings mapping leaves them out, are the spec's
/// (`SimSetup::from_value`), so that a profile is a world for any robot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimSetup {
    /// The robot spec (`assets/<robot>/robot.yaml`), relative to the
    /// working directory.
    pub robot: PathBuf,
    /// URDF path, relative to the working directory; the spec's by default.
    pub urdf: PathBuf,
    /// Bullet's world settings. `time_step` and `gravity` are the world's
    /// in either engine; the rest are Bullet's only.
    pub engine: EngineSettings,
    /// How Bullet builds the robot from the URDF. In the MuJoCo world only
    /// the inertia rule counts: the MJCF gets the masses and inertias that
    /// Bullet's import computes.
    pub import: ImportOptions,
    /// The MuJoCo world instead of Bullet's, with these settings
    /// (`experiments/sim/mujoco.yaml`; `engine: mujoco` in a settings
    /// mapping is short for that profile's). Absent: Bullet.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mujoco: Option<MujocoSettings>,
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
    /// Initial joint angles, motor order; the spec's default pose by default.
    pub initial_pose: [f64; MOTORS],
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

impl Default for SimSetup {
    /// The paper's world: MetaGym's A1GymEnv as ETG-RL builds it, default
    /// dynamics (`experiments/sim/metagym.yaml` spells it out): dt 0.002,
    /// 23 solver iterations, 13 substeps, gravity -10, pyramid friction,
    /// robot damping 0, the static-plane ground with friction 5, foot
    /// friction 1; the robot is the A1 (`assets/a1/robot.yaml`: its PD, start
    /// height 0.28 of the base COM, standing pose). Every other value is
    /// pybullet's default.
    fn default() -> Self {
        let a1 = RobotSpec::a1();
        Self {
            robot: PathBuf::from(A1_SPEC),
            urdf: a1.urdf,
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
            mujoco: None,
            ground: GroundSettings {
                shape: GroundShape::Plane,
                lateral_friction: 5.0,
                ..GroundSettings::default()
            },
            motor: a1.motor,
            foot_lateral_friction: Some(1.0),
            link_dynamics: Vec::new(),
            substeps: 13,
            base_height: a1.start_height,
            start_frame: StartFrame::Com,
            initial_pose: a1.default_pose,
            blow_up_speed: 100.0,
            control_latency: 0.002,
        }
    }
}

/// The named simulation profiles: the files under `experiments/sim/`,
/// embedded so that they are found from any working directory.
pub const PROFILES: [(&str, &str); 5] = [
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
    ("mujoco", include_str!("../../experiments/sim/mujoco.yaml")),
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

impl SimSetup {
    /// A named profile (`PROFILES`): metagym, etgrl_train, pybullet,
    /// gaitlab_v1, mujoco; for the A1 unless the profile names another robot.
    pub fn profile(name: &str) -> Result<Self, SimError> {
        Self::from_value(serde_yaml_ng::Value::String(name.into()), "simulation")
    }

    /// Reads a setup YAML; unknown keys are errors naming the file.
    pub fn from_yaml_file(path: &Path) -> Result<Self, SimError> {
        let what = format!("settings file {}", path.display());
        let text = crate::io::read_yaml(path, "settings file").map_err(|e| SimError::Invalid {
            what: what.clone(),
            message: e.detail,
        })?;
        let value = serde_yaml_ng::from_str(&text).map_err(|e| SimError::Invalid {
            what: what.clone(),
            message: e.to_string(),
        })?;
        Self::from_value(value, &what)
    }

    /// A setup from YAML: a profile name, or a mapping of settings. A
    /// mapping may start from a profile (`profile: metagym`, its other keys
    /// replacing the profile's); what it leaves out of `urdf`, `motor`,
    /// `base_height` and `initial_pose` comes from the robot spec it names
    /// (`robot`, the A1 by default), every other setting from
    /// `SimSetup::default()`. `what` names the source in errors.
    pub fn from_value(value: Value, what: &str) -> Result<Self, SimError> {
        let (mut mapping, what) = match value {
            Value::String(name) => {
                let (m, _) = resolve(profile_mapping(&name)?, what, 0)?;
                (m, format!("simulation profile '{name}'"))
            }
            Value::Mapping(given) => resolve(given, what, 0)?,
            Value::Null => (Mapping::new(), what.to_string()),
            other => {
                return Err(invalid(
                    what,
                    format!("expected a profile name or a mapping of settings, got {other:?}"),
                ))
            }
        };
        engine_shorthand(&mut mapping, &what)?;
        let robot = match mapping.get("robot") {
            None => PathBuf::from(A1_SPEC),
            Some(v) => serde_yaml_ng::from_value(v.clone())
                .map_err(|e| invalid(&what, format!("robot: {e}")))?,
        };
        let spec =
            RobotSpec::from_file(&robot).map_err(|e| invalid(&what, format!("robot: {e}")))?;
        for key in ROBOT_KEYS {
            if !mapping.contains_key(key) {
                let v = match key {
                    "urdf" => serde_yaml_ng::to_value(&spec.urdf),
                    "motor" => serde_yaml_ng::to_value(&spec.motor),
                    "base_height" => serde_yaml_ng::to_value(spec.start_height),
                    _ => serde_yaml_ng::to_value(spec.default_pose),
                };
                mapping.insert(key.into(), v.map_err(|e| invalid(&what, e.to_string()))?);
            }
        }
        let setup: Self = serde_yaml_ng::from_value(Value::Mapping(mapping))
            .map_err(|e| invalid(&what, e.to_string()))?;
        setup.check().map_err(|source| SimError::Setting {
            what: what.clone(),
            source,
        })?;
        Ok(setup)
    }

    /// This world with another robot: `urdf`, `motor`, `base_height` and
    /// `initial_pose` from the spec at `robot`, every world setting kept.
    pub fn with_robot(&self, robot: &Path) -> Result<Self, SimError> {
        let invalid = |message: String| SimError::Invalid {
            what: "simulation setup".into(),
            message,
        };
        let mut value = serde_yaml_ng::to_value(self).map_err(|e| invalid(e.to_string()))?;
        let mapping = value
            .as_mapping_mut()
            .ok_or_else(|| invalid("not a mapping".into()))?;
        for key in ROBOT_KEYS {
            mapping.remove(key);
        }
        let robot = serde_yaml_ng::to_value(robot).map_err(|e| invalid(e.to_string()))?;
        mapping.insert("robot".into(), robot);
        Self::from_value(value, "simulation setup")
    }

    pub fn check(&self) -> Result<(), ConfigError> {
        self.engine.check()?;
        if let Some(mujoco) = &self.mujoco {
            mujoco.check()?;
        }
        if self.substeps == 0 || self.substeps > 10_000 {
            return Err(ConfigError::new(
                "substeps",
                format!("substeps must be in 1..=10000, got {}", self.substeps),
            ));
        }
        for d in &self.link_dynamics {
            let mut all = std::iter::once(d.mass_scale).chain(d.inertia_scale);
            if all.any(|v| !(v.is_finite() && v > 0.0)) {
                return Err(ConfigError::new("link_dynamics", format!(
                    "link_dynamics of link '{}': scales must be finite and > 0, got mass {} inertia {:?}",
                    d.link, d.mass_scale, d.inertia_scale
                )));
            }
        }
        if !(self.control_latency.is_finite() && self.control_latency >= 0.0) {
            return Err(ConfigError::new(
                "control_latency",
                format!(
                    "control_latency must be finite and >= 0, got {}",
                    self.control_latency
                ),
            ));
        }
        self.motor.check()?;
        Ok(())
    }

    /// Control step, s.
    pub fn control_dt(&self) -> f64 {
        self.engine.time_step * self.substeps as f64
    }
}

fn invalid(what: &str, message: String) -> SimError {
    SimError::Invalid {
        what: what.to_string(),
        message,
    }
}

/// A named profile's mapping, as written.
fn profile_mapping(name: &str) -> Result<Mapping, SimError> {
    let what = format!("simulation profile '{name}'");
    let (_, text) = PROFILES.iter().find(|(n, _)| *n == name).ok_or_else(|| {
        let names: Vec<&str> = PROFILES.iter().map(|(n, _)| *n).collect();
        invalid(
            &what,
            format!("no such profile; there are {}", names.join(", ")),
        )
    })?;
    match serde_yaml_ng::from_str(text) {
        Ok(Value::Mapping(m)) => Ok(m),
        Ok(_) => Err(invalid(&what, "not a mapping".into())),
        Err(e) => Err(invalid(&what, e.to_string())),
    }
}

/// A mapping that names a profile starts from it, its own keys replacing
/// the profile's (profiles may name profiles: mujoco.yaml starts from
/// metagym.yaml); returns the mapping and its source's name for errors.
fn resolve(mut given: Mapping, what: &str, depth: usize) -> Result<(Mapping, String), SimError> {
    match given.remove("profile") {
        None => Ok((given, what.to_string())),
        Some(Value::String(name)) if depth < PROFILES.len() => {
            let (mut base, _) = resolve(profile_mapping(&name)?, what, depth + 1)?;
            for (k, v) in given {
                base.insert(k, v);
            }
            Ok((base, format!("{what} (profile '{name}')")))
        }
        Some(other) => Err(invalid(
            what,
            format!("profile must be a profile name (not a cycle), got {other:?}"),
        )),
    }
}

/// `engine: mujoco` is the mapping's world in MuJoCo, with the mujoco
/// profile's MuJoCo settings unless `mujoco` gives them; `engine: bullet`
/// is it in Bullet at the paper's engine settings (`SimSetup::default()`'s,
/// as for any key left out).
fn engine_shorthand(mapping: &mut Mapping, what: &str) -> Result<(), SimError> {
    let Some(Value::String(engine)) = mapping.get("engine").cloned() else {
        return Ok(());
    };
    mapping.remove("engine");
    match engine.as_str() {
        "bullet" => {
            mapping.remove("mujoco");
        }
        "mujoco" => {
            if !mapping.contains_key("mujoco") {
                let profile = profile_mapping("mujoco")?;
                let settings = profile.get("mujoco").cloned().unwrap_or(Value::Null);
                mapping.insert("mujoco".into(), settings);
            }
        }
        other => {
            return Err(SimError::Setting {
                what: what.to_string(),
                source: ConfigError::new(
                    "engine",
                    format!(
                        "engine must be `bullet`, `mujoco` or a mapping of Bullet settings, got '{other}'"
                    ),
                ),
            })
        }
    }
    Ok(())
}
