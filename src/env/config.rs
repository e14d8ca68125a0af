//! The gait environment's configuration: the paper's values by default, each
//! with its source.

use crate::check::ConfigError;
use crate::robot::MOTORS;
use serde::{Deserialize, Serialize};

use crate::robot::SimSetup;

/// How the MDP reads the simulation: sensors, reset and reward inputs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EnvLayer {
    /// The paper's quantities read from the simulation now: instantaneous
    /// velocities, the world-frame feet, the motor energy summed over
    /// substeps, links in contact; reset clears Bullet's contact cache.
    Gaitlab,
    /// As MetaGym's A1GymEnv with ETG-RL's wrappers computes them (sensor
    /// latency, finite differences, a zero-action step at reset; see
    /// `env/etgrl.rs`).
    Etgrl,
}

// The reward's and the terminations' settings live with their rules.
pub use super::observation::Normalization;
pub use super::reward::{RewardConfig, RewardKind};
pub use super::termination::TerminationConfig;

/// How far a start departs from the nominal one (the default pose at rest
/// at the origin, heading +x): each value uniform in +- the bound.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StartNoise {
    /// Joint angle offsets, rad.
    pub joint: f64,
    /// Base yaw, rad.
    pub yaw: f64,
    /// Base linear velocity along world x and y, m/s.
    pub linear_velocity: f64,
    /// Base angular velocity about world x, y and z, rad/s.
    pub angular_velocity: f64,
}

impl Default for StartNoise {
    /// Small departures a trot should absorb: 0.05 rad on the joints, 0.1
    /// rad of heading, 0.1 m/s and 0.1 rad/s on the base.
    fn default() -> Self {
        Self {
            joint: 0.05,
            yaw: 0.1,
            linear_velocity: 0.1,
            angular_velocity: 0.1,
        }
    }
}

impl StartNoise {
    pub fn check(&self) -> Result<(), ConfigError> {
        for (name, v) in [
            ("joint", self.joint),
            ("yaw", self.yaw),
            ("linear_velocity", self.linear_velocity),
            ("angular_velocity", self.angular_velocity),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(ConfigError::new(
                    format!("start.{name}"),
                    format!("start.{name} must be finite and >= 0, got {v}"),
                ));
            }
        }
        Ok(())
    }
}

/// One start of an episode.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Start {
    /// Added to the default pose, motor order, rad.
    pub joint_offsets: [f64; MOTORS],
    pub yaw: f64,
    /// Base linear and angular velocity, world frame.
    pub base_velocity: [f64; 6],
}

impl Start {
    /// The nominal start: nothing perturbed.
    pub fn nominal() -> Self {
        Self::default()
    }

    /// A start drawn from `noise`.
    pub fn draw(noise: &StartNoise, rng: &mut impl rand::Rng) -> Self {
        let mut u = |bound: f64| {
            if bound > 0.0 {
                rng.gen_range(-bound..=bound)
            } else {
                0.0
            }
        };
        let joint_offsets = std::array::from_fn(|_| u(noise.joint));
        let yaw = u(noise.yaw);
        let (v, w) = (noise.linear_velocity, noise.angular_velocity);
        let base_velocity = [u(v), u(v), 0.0, u(w), u(w), u(w)];
        Self {
            joint_offsets,
            yaw,
            base_velocity,
        }
    }
}

/// The environment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EnvConfig {
    /// The simulation: a profile name (`metagym`, the default and the
    /// paper's world; `etgrl_train`, `pybullet`, `gaitlab_v1`: the files
    /// under experiments/sim/), or a settings mapping, which may start from
    /// a profile and name another robot
    /// (`{profile: metagym, robot: assets/aliengo/robot.yaml}`).
    #[serde(deserialize_with = "sim_or_profile")]
    pub sim: SimSetup,
    /// `gaitlab` (default) or `etgrl` (MetaGym's sensors and reset).
    pub layer: EnvLayer,
    /// Control steps an episode (paper: 600 x 0.026 s = 15.6 s).
    pub episode_steps: usize,
    /// Residual bound: policy output in [-1, 1] times this, rad (ETG: 0.3).
    pub residual_bound: f64,
    pub observation: Normalization,
    pub reward: RewardConfig,
    pub termination: TerminationConfig,
    /// Uniform perturbation of the initial joint angles, +- rad (0: none).
    pub initial_joint_noise: f64,
    /// Training resets drawn from this start distribution (joints, heading,
    /// base velocities), from the environments' own seeds: the held-out
    /// distribution with none of its draws (issue 26's control, in which
    /// PPO sees perturbed starts as the ES does). Absent (the default, the
    /// paper's): the nominal start plus `initial_joint_noise`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub training_starts: Option<StartNoise>,
}

fn sim_or_profile<'de, D: serde::Deserializer<'de>>(d: D) -> Result<SimSetup, D::Error> {
    let value = serde_yaml_ng::Value::deserialize(d)?;
    SimSetup::from_value(value, "env.sim").map_err(serde::de::Error::custom)
}

impl Default for EnvConfig {
    fn default() -> Self {
        Self {
            sim: SimSetup::default(),
            layer: EnvLayer::Gaitlab,
            episode_steps: 600,
            residual_bound: 0.3,
            observation: Normalization::Etg,
            reward: RewardConfig::default(),
            termination: TerminationConfig::default(),
            initial_joint_noise: 0.0,
            training_starts: None,
        }
    }
}

impl EnvConfig {
    pub fn check(&self) -> Result<(), ConfigError> {
        self.sim.check()?;
        if let Some(y) = self.termination.max_abs_yaw {
            if y.is_nan() || y <= 0.0 {
                return Err(ConfigError::new(
                    "termination.max_abs_yaw",
                    format!(
                    "termination.max_abs_yaw must be > 0 (or null for no heading limit), got {y}"
                ),
                ));
            }
        }
        if self.episode_steps == 0 {
            return Err(ConfigError::new(
                "episode_steps",
                "episode_steps must be >= 1",
            ));
        }
        for (name, v) in [
            ("residual_bound", self.residual_bound),
            ("reward.scale", self.reward.scale),
            ("initial_joint_noise", self.initial_joint_noise),
        ] {
            if !v.is_finite() || v < 0.0 {
                return Err(ConfigError::new(
                    name,
                    format!("{name} must be finite and >= 0, got {v}"),
                ));
            }
        }
        self.reward.check()?;
        if let Some(noise) = &self.training_starts {
            noise.check().map_err(|e| e.prefixed("training_"))?;
            if self.initial_joint_noise > 0.0 {
                return Err(ConfigError::new(
                    "training_starts",
                    format!(
                        "training_starts and initial_joint_noise ({}) both perturb the training \
                     resets; set one",
                        self.initial_joint_noise
                    ),
                ));
            }
        }
        Ok(())
    }
}
