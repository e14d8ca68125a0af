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
