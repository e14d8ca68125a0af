//! Quadrupeds: the robot spec, joints, the PD motor, leg kinematics, and
//! the world that steps one.

pub mod kinematics;
pub mod latency;
pub mod pd;
pub mod quadruped;
pub mod run;
pub mod scenario;
pub mod setup;
pub mod spec;

pub use pd::PdConfig;
pub use quadruped::{rpy_from_quaternion, Quadruped, QuadrupedSim, RobotState};
pub use setup::{LinkDynamics, SimSetup, StartFrame, PROFILES};
pub use spec::RobotSpec;

/// Motors of a quadruped: four legs of three (abduction, hip, knee).
pub const MOTORS: usize = 12;
/// Legs, in the order FR, FL, RR, RL.
pub const LEGS: usize = 4;
