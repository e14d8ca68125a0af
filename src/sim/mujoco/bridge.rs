//! The cxx bridge to the MuJoCo shim (`cpp/mujoco_world.h`): MuJoCo calls
//! only. The model text, the index maps and every frame conversion are
//! Rust's (`mjcf.rs`, `world.rs`).

#[cxx::bridge(namespace = "gaitlab")]
pub mod ffi {
    unsafe extern "C++" {
        include!("gaitlab/cpp/mujoco_world.h");

        type MujocoWorld;

        fn new_mujoco_world(mjcf: &str) -> Result<UniquePtr<MujocoWorld>>;
        fn mujoco_version() -> String;
        fn sizes(self: &MujocoWorld, out5: &mut [i32]) -> Result<()>;
        fn name_id(self: &MujocoWorld, kind: i32, name: &str) -> i32;
        fn joint_address(self: &MujocoWorld, joint: i32, out2: &mut [i32]) -> Result<()>;
        fn geom_bodies(self: &MujocoWorld, out: &mut [i32]) -> Result<()>;
        fn set_ctrl(self: Pin<&mut MujocoWorld>, ctrl: &[f64]) -> Result<()>;
        fn step(self: Pin<&mut MujocoWorld>);
        fn qpos(self: &MujocoWorld, out: &mut [f64]) -> Result<()>;
        fn qvel(self: &MujocoWorld, out: &mut [f64]) -> Result<()>;
        fn set_state(
            self: Pin<&mut MujocoWorld>,
            qpos: &[f64],
            qvel: &[f64],
            clear_warmstart: bool,
        ) -> Result<()>;
        fn body_states(self: &MujocoWorld, out20n: &mut [f64]) -> Result<()>;
        fn contacts(self: &MujocoWorld) -> Vec<f64>;
    }
}

// SAFETY: a MujocoWorld owns its mjModel and mjData and is only ever used
// from one thread at a time (moved, never shared); MuJoCo keeps no
// thread-affine state in them.
unsafe impl Send for ffi::MujocoWorld {}
