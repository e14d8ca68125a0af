//! The cxx bridge to the C++ shim (`cpp/bullet_world.h`).
//!
//! These plain structs are the whole interface: Rust fills them from the
//! engine settings and the parsed URDF, C++ turns them into Bullet objects.
//! Higher-level, documented types live in `engine.rs`, `urdf.rs`, `world.rs`.

#[cxx::bridge(namespace = "gaitlab")]
pub mod ffi {
    /// Engine settings passed to the world; see `EngineSettings` in
    /// `engine.rs` for each field's meaning and pybullet's default.
    #[derive(Debug, Clone, Copy, PartialEq)]
    struct EngineSettings {
        time_step: f64,
        gravity: [f64; 3],
        solver_iterations: i32,
        erp: f64,
        contact_erp: f64,
        friction_erp: f64,
        global_cfm: f64,
        split_impulse: bool,
        split_impulse_penetration_threshold: f64,
        linear_slop: f64,
        warmstarting_factor: f64,
        restitution_velocity_threshold: f64,
        least_squares_residual_threshold: f64,
        contact_breaking_threshold: f64,
        broadphase_margin: f64,
        cone_friction: bool,
    }

    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    enum ShapeKind {
        Box,
        Sphere,
        Cylinder,
        Capsule,
        /// A static plane (btStaticPlaneShape); `size` is its normal.
        Plane,
    }

    /// One collision primitive. `size`: box full extents; sphere [r, 0, 0];
    /// cylinder and capsule [r, length, 0]. Origin in the URDF link frame.
    #[derive(Debug, Clone, Copy, PartialEq)]
    struct ShapeDesc {
        kind: ShapeKind,
        size: [f64; 3],
        xyz: [f64; 3],
        rpy: [f64; 3],
    }

    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    enum JointKind {
        Fixed,
        Revolute,
        Continuous,
    }

    /// pybullet's `<contact>` parameters; unset ones keep Bullet's defaults.
    #[derive(Debug, Clone, Copy, PartialEq, Default)]
    struct ContactDesc {
        has_lateral_friction: bool,
        lateral_friction: f64,
        has_rolling_friction: bool,
        rolling_friction: f64,
        has_spinning_friction: bool,
        spinning_friction: f64,
        has_restitution: bool,
        restitution: f64,
        has_inertia_scaling: bool,
        inertia_scaling: f64,
    }

    /// One link in Bullet order (index 0 is the base). `parent` is the
    /// Bullet link index of the parent (-1: the base).
    #[derive(Debug, Clone, Copy, PartialEq)]
    struct LinkDesc {
        parent: i32,
        joint: JointKind,
        joint_xyz: [f64; 3],
        joint_rpy: [f64; 3],
        axis: [f64; 3],
        lower: f64,
        upper: f64,
        damping: f64,
        friction: f64,
        max_force: f64,
        max_velocity: f64,
        mass: f64,
        inertial_xyz: [f64; 3],
        inertial_rpy: [f64; 3],
        /// ixx ixy ixz iyy iyz izz, used only with `inertia_from_file`.
        inertia: [f64; 6],
        /// Factor on the URDF mass (pybullet's changeDynamics(mass=...)).
        mass_scale: f64,
        /// Factors on the principal inertia computed at the URDF mass
        /// (changeDynamics(localInertiaDiagonal=...) after a mass change).
        inertia_scale: [f64; 3],
        first_shape: u32,
        num_shapes: u32,
        contact: ContactDesc,
    }

    #[derive(Debug, Clone, PartialEq)]
    struct BodyDesc {
        links: Vec<LinkDesc>,
        shapes: Vec<ShapeDesc>,
        base_xyz: [f64; 3],
        base_quat: [f64; 4],
        self_collision: bool,
        inertia_from_file: bool,
        implicit_cylinder: bool,
        cylinder_hull_segments: i32,
        collision_margin: f64,
        linear_damping: f64,
        angular_damping: f64,
        max_applied_impulse: f64,
        max_coordinate_velocity: f64,
        disabled_motor_rows: bool,
        broadphase_self_pairs: bool,
    }

    unsafe extern "C++" {
        include!("gaitlab/cpp/bullet_world.h");

        type World;

        fn new_world(settings: &EngineSettings) -> UniquePtr<World>;
        fn add_body(self: Pin<&mut World>, desc: &BodyDesc) -> Result<i32>;
        fn num_links(self: &World, body: i32) -> Result<i32>;
        fn num_dofs(self: &World, body: i32) -> Result<i32>;
        fn mass_properties(self: &World, body: i32, out11n: &mut [f64]) -> Result<()>;
        fn set_joint_torques(self: Pin<&mut World>, body: i32, torques: &[f64]) -> Result<()>;
        fn step(self: Pin<&mut World>);
        fn base_state(self: &World, body: i32, out13: &mut [f64]) -> Result<()>;
        fn joint_state(self: &World, body: i32, q: &mut [f64], qd: &mut [f64]) -> Result<()>;
        fn link_states(self: &World, body: i32, out13n: &mut [f64]) -> Result<()>;
        fn contacts(
            self: &World,
            body: i32,
            other: i32,
            counts: &mut [i32],
            normal_forces: &mut [f64],
        ) -> Result<()>;
        fn reset_base(
            self: Pin<&mut World>,
            body: i32,
            pose7: &[f64],
            velocity6: &[f64],
        ) -> Result<()>;
        fn reset_joints(self: Pin<&mut World>, body: i32, q: &[f64], qd: &[f64]) -> Result<()>;
        fn clear_contacts(self: Pin<&mut World>, body: i32) -> Result<()>;
    }
}

// SAFETY: a World is only ever used from one thread at a time (it is moved,
// never shared); Bullet's world holds no thread-affine state.
unsafe impl Send for ffi::World {}
