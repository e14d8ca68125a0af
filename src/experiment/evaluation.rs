//! Deterministic evaluation: one 600-step episode in a fresh world with the
//! policy's mean action, recorded step by step for the tables and figures.

use std::fmt::Write as _;
use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::env::observation::base_rotation;
use crate::env::{EnvConfig, GaitEnv, TrajectoryGenerator, OBS_DIM};
use crate::robot::A1;

/// Summary of one evaluation episode.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct EvalSummary {
    pub episode_return: f64,
    pub length: usize,
    pub fell: bool,
    pub distance: f64,
    pub speed: f64,
    pub roll_std: f64,
    pub roll_mean: f64,
    pub roll_max: f64,
    pub roll_min: f64,
    pub pitch_std: f64,
    pub pitch_mean: f64,
    pub pitch_max: f64,
    pub pitch_min: f64,
}

/// One recorded step: time, base x y z, roll pitch yaw, body-frame roll and
/// pitch rates, and the four feet in the base frame (x, z).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EvalStep {
    pub t: f64,
    pub base: [f64; 3],
    pub rpy: [f64; 3],
    pub rates: [f64; 3],
    pub feet_body: [[f64; 3]; 4],
}

fn stats(v: &[f64]) -> (f64, f64, f64, f64) {
    let n = v.len().max(1) as f64;
    let mean = v.iter().sum::<f64>() / n;
    let std = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n).sqrt();
    let max = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let min = v.iter().copied().fold(f64::INFINITY, f64::min);
    (std, mean, max, min)
}

/// Runs the evaluation episode.
pub fn evaluate_policy(
    env_config: &EnvConfig,
    a1: &Arc<A1>,
    generator: Option<Arc<dyn TrajectoryGenerator>>,
    policy: &dyn Fn(&[f64; OBS_DIM]) -> [f64; 12],
) -> Result<(EvalSummary, Vec<EvalStep>), String> {
    let mut env = GaitEnv::new(env_config.clone(), a1.clone(), 0, 0).map_err(|e| e.to_string())?;
    env.set_generator(generator);
    let mut obs = env.reset().map_err(|e| e.to_string())?;
    let start_x = env.state().base.position[0];
    let mut steps = Vec::new();
    let (mut ret, mut fell) = (0.0, false);
    for _ in 0..env_config.episode_steps {
        let s = env.step(&policy(&obs)).map_err(|e| e.to_string())?;
        ret += s.reward;
        obs = s.obs;
        let st = env.state();
        let r = base_rotation(st);
        let rates = r.inverse() * nalgebra::Vector3::from(st.base.angular_velocity);
        let base = nalgebra::Vector3::from(st.base.position);
        let feet_body = st.foot_position.map(|p| {
            let v = r.inverse() * (nalgebra::Vector3::from(p) - base);
            [v[0], v[1], v[2]]
        });
        steps.push(EvalStep {
            t: st.time,
            base: st.base.position,
            rpy: st.rpy,
            rates: [rates[0], rates[1], rates[2]],
            feet_body,
        });
        if s.terminated {
            fell = true;
            break;
        }
        if s.truncated {
            break;
        }
    }
    let roll: Vec<f64> = steps.iter().map(|s| s.rpy[0]).collect();
    let pitch: Vec<f64> = steps.iter().map(|s| s.rpy[1]).collect();
    let (roll_std, roll_mean, roll_max, roll_min) = stats(&roll);
    let (pitch_std, pitch_mean, pitch_max, pitch_min) = stats(&pitch);
    let distance = steps.last().map(|s| s.base[0]).unwrap_or(start_x) - start_x;
    let length = steps.len();
    let summary = EvalSummary {
        episode_return: ret,
        length,
        fell,
        distance,
        speed: distance / (length.max(1) as f64 * env_config.sim.control_dt()),
        roll_std,
        roll_mean,
        roll_max,
        roll_min,
        pitch_std,
        pitch_mean,
        pitch_max,
        pitch_min,
    };
    Ok((summary, steps))
}

pub const TRAJECTORY_HEADER: &str =
    "t,x,y,z,roll,pitch,yaw,roll_rate,pitch_rate,yaw_rate,FR_x,FR_z,FL_x,FL_z,RR_x,RR_z,RL_x,RL_z";

pub fn trajectory_csv(steps: &[EvalStep]) -> String {
    let mut out = format!("{TRAJECTORY_HEADER}\n");
    for s in steps {
        let _ = write!(
            out,
            "{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6}",
            s.t,
            s.base[0],
            s.base[1],
            s.base[2],
            s.rpy[0],
            s.rpy[1],
            s.rpy[2],
            s.rates[0],
            s.rates[1],
            s.rates[2]
        );
        for f in &s.feet_body {
            let _ = write!(out, ",{:.6},{:.6}", f[0], f[2]);
        }
        out.push('\n');
    }
    out
}
