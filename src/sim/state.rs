//! What a world reports, in either engine: body ids, the base's and the
//! links' states in gaitlab's (pybullet's) conventions.

/// Index of a body in its world.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BodyId(pub i32);

/// Base state: the pose of the base's centre-of-mass frame and its velocity,
/// world frame. This is pybullet's convention (getBasePositionAndOrientation
/// reports the COM, not the URDF base frame); the A1's COM is 12.7 mm ahead
/// of its URDF frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BaseState {
    pub position: [f64; 3],
    /// Quaternion x, y, z, w.
    pub orientation: [f64; 4],
    pub linear_velocity: [f64; 3],
    pub angular_velocity: [f64; 3],
}

/// State of one link (not the base): URDF link frame pose, COM velocity.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LinkState {
    pub position: [f64; 3],
    pub orientation: [f64; 4],
    pub linear_velocity: [f64; 3],
    pub angular_velocity: [f64; 3],
}
