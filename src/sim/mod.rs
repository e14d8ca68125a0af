//! The engines: Bullet's (engine settings, URDF models, the multibody world)
//! and MuJoCo's (its settings, the MJCF written from the same models), and
//! the `World` that steps either.

mod bridge;
pub mod bullet;
pub mod engine;
pub mod error;
pub mod mujoco;
pub mod state;
pub mod urdf;
pub mod world;

/// A model's collision primitives (the render draws them).
pub use bridge::ffi::{ShapeDesc, ShapeKind};
pub use bullet::BulletWorld;
pub use engine::{EngineSettings, GroundSettings, GroundShape, ImportOptions};
pub use error::SimError;
pub use mujoco::MujocoSettings;
pub use state::{BaseState, BodyId, LinkState};
pub use urdf::{ModelLink, RobotModel};
pub use world::World;
