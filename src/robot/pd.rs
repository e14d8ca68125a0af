//! The PD motor, applied every simulation substep as the paper's code does
//! (pybullet's own motors disabled): tau = kp (q* - q) - kd qdot, clipped.

use super::MOTORS;
use serde::{Deserialize, Serialize};

/// PD gains per motor (motor order FR, FL, RR, RL x abduction, hip, knee).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PdConfig {
    /// Position gain, N m/rad. ETG-RL: 80 on all joints (motion_imitation: 100).
    pub kp: [f64; MOTORS],
    /// Velocity gain, N m s/rad. ETG-RL: 1 (abduction), 2 (hip), 2 (knee).
    pub kd: [f64; MOTORS],
    /// Torque limit, N m. ETG-RL: 33.5 (motion_imitation: none).
    pub torque_limit: f64,
}

impl Default for PdConfig {
    fn default() -> Self {
        Self {
            kp: [80.0; 12],
            kd: [1.0, 2.0, 2.0, 1.0, 2.0, 2.0, 1.0, 2.0, 2.0, 1.0, 2.0, 2.0],
            torque_limit: 33.5,
        }
    }
}

impl PdConfig {
    /// Gains finite and >= 0, a torque limit > 0; errors name the key.
    pub fn check(&self) -> Result<(), crate::check::ConfigError> {
        use crate::check::ConfigError;
        for (name, gains) in [("kp", &self.kp), ("kd", &self.kd)] {
            if let Some((i, g)) = gains
                .iter()
                .enumerate()
                .find(|(_, g)| !(g.is_finite() && **g >= 0.0))
            {
                return Err(ConfigError::new(
                    format!("motor.{name}[{i}]"),
                    format!("motor.{name}[{i}] must be finite and >= 0, got {g}"),
                ));
            }
        }
        if self.torque_limit.is_nan() || self.torque_limit <= 0.0 {
            return Err(ConfigError::new(
                "motor.torque_limit",
                format!("motor.torque_limit must be > 0, got {}", self.torque_limit),
            ));
        }
        Ok(())
    }

    /// Torques for targets `q_target` at joint state (`q`, `qd`).
    pub fn torques(
        &self,
        q_target: &[f64; MOTORS],
        q: &[f64; MOTORS],
        qd: &[f64; MOTORS],
    ) -> [f64; MOTORS] {
        std::array::from_fn(|i| {
            let tau = self.kp[i] * (q_target[i] - q[i]) - self.kd[i] * qd[i];
            tau.clamp(-self.torque_limit, self.torque_limit)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pd_law_and_clip() {
        let pd = PdConfig::default();
        let mut target = [0.0; 12];
        target[1] = 0.1;
        let q = [0.0; 12];
        let mut qd = [0.0; 12];
        qd[0] = 1.0;
        let tau = pd.torques(&target, &q, &qd);
        assert!((tau[1] - 8.0).abs() < 1e-12);
        assert!((tau[0] + 1.0).abs() < 1e-12);
        target[2] = 10.0;
        assert_eq!(pd.torques(&target, &q, &qd)[2], 33.5);
    }
}
