//! Leg kinematics of a quadruped (the A1's and the Aliengo's shape), from
//! the URDF chain: hip abduction about x at the hip, a lateral offset to the
//! thigh, hip and knee pitch about y, thigh and calf lengths along -z.

use crate::sim::RobotModel;

/// Geometry of one leg in the base frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LegGeometry {
    /// Hip abduction joint position in the base frame, m.
    pub hip: [f64; 3],
    /// Lateral offset from the abduction joint to the hip pitch joint, m.
    pub thigh_offset: f64,
    pub thigh_length: f64,
    pub calf_length: f64,
}

/// A leg the geometry cannot be read from (which joint or link, why).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct LegError(pub String);

impl LegGeometry {
    /// A leg read from the URDF: the abduction, hip and knee joints and the
    /// foot link. Each offset is the sum of the joint origins between two
    /// frames (0 + x = x: for parent and child the URDF's decimals come
    /// through exactly). The chain must have this shape: no
    /// rotated joint origins, the hip pitch joint beside the abduction joint
    /// (an offset along y only), the knee below the hip and the foot below
    /// the knee (offsets along z only).
    pub fn from_model(model: &RobotModel, joints: [&str; 3], foot: &str) -> Result<Self, LegError> {
        let link_of_joint = |joint: &str| -> Result<usize, LegError> {
            model
                .links
                .iter()
                .position(|l| l.joint_name.as_deref() == Some(joint))
                .ok_or_else(|| LegError(format!("no joint '{joint}'")))
        };
        let foot_link = model
            .link_index(foot)
            .map_err(|e| LegError(e.to_string()))?;
        let [abduction, hip, knee] = [
            link_of_joint(joints[0])?,
            link_of_joint(joints[1])?,
            link_of_joint(joints[2])?,
        ];
        let offset = |from: usize, to: usize| chain_offset(model, from, to);
        let shape_error = |what: &str, v: [f64; 3]| {
            LegError(format!(
                "leg of '{}': {what}, got the offset {v:?}; this robot's legs are not the \
                 abduction-hip-knee chain gaitlab's kinematics assume",
                joints[0]
            ))
        };
        let hip_position = offset(0, abduction)?;
        let to_hip = offset(abduction, hip)?;
        if to_hip[0] != 0.0 || to_hip[2] != 0.0 {
            return Err(shape_error(
                "the hip pitch joint must be offset from the abduction joint along y only",
                to_hip,
            ));
        }
        let thigh = offset(hip, knee)?;
        if thigh[0] != 0.0 || thigh[1] != 0.0 || thigh[2] >= 0.0 {
            return Err(shape_error(
                "the knee must be straight below the hip pitch joint",
                thigh,
            ));
        }
        let calf = offset(knee, foot_link)?;
        if calf[0] != 0.0 || calf[1] != 0.0 || calf[2] >= 0.0 {
            return Err(shape_error(
                "the foot must be straight below the knee",
                calf,
            ));
        }
        Ok(Self {
            hip: hip_position,
            thigh_offset: to_hip[1],
            thigh_length: -thigh[2],
            calf_length: -calf[2],
        })
    }
}

/// The summed origins of the joints from link `from` (exclusive) down to
/// link `to`; the joints must have unrotated origins.
fn chain_offset(model: &RobotModel, from: usize, to: usize) -> Result<[f64; 3], LegError> {
    let mut chain = Vec::new();
    let mut k = to;
    while k != from {
        if k == 0 {
            return Err(LegError(format!(
                "link '{}' is not below link '{}'",
                model.links[to].name, model.links[from].name
            )));
        }
        chain.push(k);
        k = (model.links[k].desc.parent + 1) as usize;
    }
    let mut sum = [0.0; 3];
    for &k in chain.iter().rev() {
        let desc = &model.links[k].desc;
        if desc.joint_rpy != [0.0; 3] {
            return Err(LegError(format!(
                "joint '{}' has a rotated origin (rpy {:?}); the leg geometry is \
                 read from unrotated joint origins only",
                model.links[k].joint_name.as_deref().unwrap_or("?"),
                desc.joint_rpy
            )));
        }
        for (s, x) in sum.iter_mut().zip(desc.joint_xyz) {
            *s += x;
        }
    }
    Ok(sum)
}

impl LegGeometry {
    /// Foot (toe frame) position in the base frame for joint angles
    /// [abduction, hip, knee].
    pub fn foot_position(&self, q: [f64; 3]) -> [f64; 3] {
        let (s0, c0) = q[0].sin_cos();
        let (s1, c1) = q[1].sin_cos();
        let (s12, c12) = (q[1] + q[2]).sin_cos();
        // In the abduction frame: pitch chain in the x-z plane, offset along y.
        let x = -self.thigh_length * s1 - self.calf_length * s12;
        let z = -self.thigh_length * c1 - self.calf_length * c12;
        let y = self.thigh_offset;
        // Rotate about x by the abduction angle.
        [
            self.hip[0] + x,
            self.hip[1] + c0 * y - s0 * z,
            self.hip[2] + s0 * y + c0 * z,
        ]
    }
}

/// Joint angles for a foot target, and whether the target was out of reach
/// (then the nearest reachable point along the way was used).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkSolution {
    pub q: [f64; 3],
    pub clamped: bool,
}

impl LegGeometry {
    /// Analytic inverse kinematics: foot position in the base frame to
    /// [abduction, hip, knee], on the A1's branch (knee bent backward,
    /// foot below the hip). An unreachable target is clamped to the
    /// workspace boundary and flagged; the result is never NaN.
    pub fn inverse(&self, foot: [f64; 3]) -> IkSolution {
        let (l1, l2, d) = (self.thigh_length, self.calf_length, self.thigh_offset);
        let margin = 1e-9;
        let mut clamped = false;
        let x = foot[0] - self.hip[0];
        let (y, z) = (foot[1] - self.hip[1], foot[2] - self.hip[2]);
        // Abduction: (y, z) is (d, z') rotated by q0, with z' <= 0 the
        // sagittal-chain height below the hip.
        let r2 = y * y + z * z;
        let mut zp2 = r2 - d * d;
        if zp2.is_nan() || zp2 <= margin * margin {
            zp2 = margin * margin;
            clamped = true;
        }
        let mut zp = -zp2.sqrt();
        let q0 = z.atan2(y) - zp.atan2(d);
        // Sagittal two-link chain to (x, zp).
        let mut x = x;
        let mut dist = (x * x + zp * zp).sqrt();
        let (lo, hi) = ((l1 - l2).abs() + margin, l1 + l2 - margin);
        if dist > hi || dist < lo {
            let target = dist.clamp(lo, hi);
            if dist > 0.0 {
                x *= target / dist;
                zp *= target / dist;
            } else {
                zp = -target;
            }
            dist = target;
            clamped = true;
        }
        let cos_knee = ((dist * dist - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)).clamp(-1.0, 1.0);
        let q2 = -cos_knee.acos();
        let q1 = (-x).atan2(-zp) - (l2 * q2.sin()).atan2(l1 + l2 * q2.cos());
        let wrap = |a: f64| {
            (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
        };
        IkSolution {
            q: [wrap(q0), q1, q2],
            clamped,
        }
    }
}
