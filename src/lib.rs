//! gaitlab: a reproduction harness for quadruped gait learning (EEPPO, SAC)
//! on the Bullet physics engine.

pub mod bench;
pub mod check;
pub mod crosscheck;
pub mod env;
pub mod experiment;
pub mod ftg;
pub mod gait;
pub mod io;
pub mod plot;
pub mod provenance;
pub mod results;
pub mod rl;
pub mod robot;
pub mod sim;
