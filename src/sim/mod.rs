//! The Bullet bridge: engine settings, URDF models, and worlds that step them.

mod bridge;
pub mod engine;
pub mod error;
pub mod urdf;
pub mod world;

/// A model's collision primitives (the render draws them).
pub use bridge::ffi::{ShapeDesc, ShapeKind};
pub use engine::{EngineSettings, GroundSettings, GroundShape, ImportOptions};
pub use error::SimError;
pub use urdf::{ModelLink, RobotModel};
pub use world::{BaseState, BodyId, LinkState, World};
