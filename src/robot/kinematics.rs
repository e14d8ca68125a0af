//! Leg forward kinematics of the A1, from the URDF chain: hip abduction about
//! x at the hip, a lateral offset to the thigh, hip and knee pitch about y,
//! thigh and calf lengths along -z.

/// Geometry of one leg in the base frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegGeometry {
    /// Hip abduction joint position in the base frame, m.
    pub hip: [f64; 3],
    /// Lateral offset from the abduction joint to the hip pitch joint, m.
    pub thigh_offset: f64,
    pub thigh_length: f64,
    pub calf_length: f64,
}

/// The A1's four legs (FR, FL, RR, RL), from `assets/a1/a1.urdf`.
pub const A1_LEGS: [LegGeometry; 4] = [
    LegGeometry {
        hip: [0.183, -0.047, 0.0],
        thigh_offset: -0.08505,
        thigh_length: 0.2,
        calf_length: 0.2,
    },
    LegGeometry {
        hip: [0.183, 0.047, 0.0],
        thigh_offset: 0.08505,
        thigh_length: 0.2,
        calf_length: 0.2,
    },
    LegGeometry {
        hip: [-0.183, -0.047, 0.0],
        thigh_offset: -0.08505,
        thigh_length: 0.2,
        calf_length: 0.2,
    },
    LegGeometry {
        hip: [-0.183, 0.047, 0.0],
        thigh_offset: 0.08505,
        thigh_length: 0.2,
        calf_length: 0.2,
    },
];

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
