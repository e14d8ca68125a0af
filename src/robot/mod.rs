//! The Unitree A1: joints, the PD motor, leg kinematics.

pub mod a1;
pub mod kinematics;
pub mod latency;
pub mod pd;
pub mod run;
pub mod scenario;

pub use a1::{
    rpy_from_quaternion, A1Setup, A1Sim, A1State, LinkDynamics, StartFrame, A1, DEFAULT_POSE,
    FOOT_LINKS, MOTOR_NAMES,
};
pub use pd::PdConfig;
