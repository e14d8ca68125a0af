//! MuJoCo, the second engine: its settings, the MJCF of a scene written
//! from gaitlab's model, and the world that steps it (Debian's libmujoco
//! 2.2.2 through `cpp/mujoco_world.cc`).

mod bridge;
pub mod mjcf;
pub mod settings;
pub mod world;

pub use mjcf::{MassProperties, Scene};
pub use settings::{Cone, FrictionCombination, Integrator, MujocoSettings, Solver};
pub use world::{bullet_mass_properties, version, MujocoWorld};
