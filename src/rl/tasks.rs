//! Small continuous-control tasks, in Rust, for testing the learners.
//! Both are vectorised, auto-resetting and seeded.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::vec_env::{EnvFailure, Transition, VecEnvironment};

/// A point in the unit square moving toward a random goal. Action: velocity
/// in [-1, 1]^2 times 0.1 per step. Reward: -distance to the goal. Reaching
/// within 0.05 terminates; 50 steps truncate. Observation: position and the
/// offset to the goal.
pub struct PointMass {
    n: usize,
    pos: Vec<[f64; 2]>,
    goal: Vec<[f64; 2]>,
    t: Vec<usize>,
    ret: Vec<f64>,
    rng: ChaCha8Rng,
}

impl PointMass {
    pub const HORIZON: usize = 50;

    pub fn new(n: usize) -> Self {
        Self {
            n,
            pos: vec![[0.0; 2]; n],
            goal: vec![[0.0; 2]; n],
            t: vec![0; n],
            ret: vec![0.0; n],
            rng: ChaCha8Rng::seed_from_u64(0),
        }
    }

    fn reset_one(&mut self, i: usize) {
        self.pos[i] = [self.rng.gen_range(-1.0..1.0), self.rng.gen_range(-1.0..1.0)];
        self.goal[i] = [self.rng.gen_range(-1.0..1.0), self.rng.gen_range(-1.0..1.0)];
        self.t[i] = 0;
        self.ret[i] = 0.0;
    }

    fn obs_one(&self, i: usize) -> [f32; 4] {
        let (p, g) = (self.pos[i], self.goal[i]);
        [
            p[0] as f32,
            p[1] as f32,
            (g[0] - p[0]) as f32,
            (g[1] - p[1]) as f32,
        ]
    }

    fn all_obs(&self) -> Vec<f32> {
        (0..self.n).flat_map(|i| self.obs_one(i)).collect()
    }
}

impl VecEnvironment for PointMass {
    fn num_envs(&self) -> usize {
        self.n
    }
    fn obs_dim(&self) -> usize {
        4
    }
    fn action_dim(&self) -> usize {
        2
    }
    fn reset(&mut self, seed: u64) -> Result<Vec<f32>, EnvFailure> {
        self.rng = ChaCha8Rng::seed_from_u64(seed);
        for i in 0..self.n {
            self.reset_one(i);
        }
        Ok(self.all_obs())
    }
    fn step(&mut self, actions: &[f32]) -> Result<Transition, EnvFailure> {
        let mut tr = Transition::default();
        for i in 0..self.n {
            for k in 0..2 {
                let a = (actions[2 * i + k] as f64).clamp(-1.0, 1.0);
                self.pos[i][k] = (self.pos[i][k] + 0.1 * a).clamp(-1.5, 1.5);
            }
            let d = ((self.pos[i][0] - self.goal[i][0]).powi(2)
                + (self.pos[i][1] - self.goal[i][1]).powi(2))
            .sqrt();
            self.t[i] += 1;
            let reward = -d;
            self.ret[i] += reward;
            let terminated = d < 0.05;
            let truncated = !terminated && self.t[i] >= Self::HORIZON;
            tr.rewards.push(reward as f32);
            tr.terminated.push(terminated);
            tr.truncated.push(truncated);
            if terminated || truncated {
                tr.final_obs.push(Some(self.obs_one(i).to_vec()));
                tr.episodes.push((self.ret[i], self.t[i]));
                self.reset_one(i);
            } else {
                tr.final_obs.push(None);
            }
        }
        tr.obs = self.all_obs();
        Ok(tr)
    }
}

/// Pendulum swing-up (gym's Pendulum-v1): torque in [-2, 2] N m (action
/// times 2), reward -(theta^2 + 0.1 thetadot^2 + 0.001 u^2), 200 steps,
/// random start. Observation: cos, sin, angular velocity.
pub struct Pendulum {
    n: usize,
    th: Vec<f64>,
    thdot: Vec<f64>,
    t: Vec<usize>,
    ret: Vec<f64>,
    rng: ChaCha8Rng,
}

impl Pendulum {
    pub const HORIZON: usize = 200;

    pub fn new(n: usize) -> Self {
        Self {
            n,
            th: vec![0.0; n],
            thdot: vec![0.0; n],
            t: vec![0; n],
            ret: vec![0.0; n],
            rng: ChaCha8Rng::seed_from_u64(0),
        }
    }

    fn reset_one(&mut self, i: usize) {
        self.th[i] = self
            .rng
            .gen_range(-std::f64::consts::PI..std::f64::consts::PI);
        self.thdot[i] = self.rng.gen_range(-1.0..1.0);
        self.t[i] = 0;
        self.ret[i] = 0.0;
    }

    fn obs_one(&self, i: usize) -> [f32; 3] {
        [
            self.th[i].cos() as f32,
            self.th[i].sin() as f32,
            self.thdot[i] as f32,
        ]
    }

    fn all_obs(&self) -> Vec<f32> {
        (0..self.n).flat_map(|i| self.obs_one(i)).collect()
    }
}

impl VecEnvironment for Pendulum {
    fn num_envs(&self) -> usize {
        self.n
    }
    fn obs_dim(&self) -> usize {
        3
    }
    fn action_dim(&self) -> usize {
        1
    }
    fn reset(&mut self, seed: u64) -> Result<Vec<f32>, EnvFailure> {
        self.rng = ChaCha8Rng::seed_from_u64(seed);
        for i in 0..self.n {
            self.reset_one(i);
        }
        Ok(self.all_obs())
    }
    fn step(&mut self, actions: &[f32]) -> Result<Transition, EnvFailure> {
        let (g, m, l, dt) = (10.0, 1.0, 1.0, 0.05);
        let mut tr = Transition::default();
        #[allow(clippy::needless_range_loop)]
        for i in 0..self.n {
            let u = 2.0 * (actions[i] as f64).clamp(-1.0, 1.0);
            let th = self.th[i];
            let norm = (th + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                - std::f64::consts::PI;
            let cost = norm * norm + 0.1 * self.thdot[i] * self.thdot[i] + 0.001 * u * u;
            let thdot = (self.thdot[i]
                + (3.0 * g / (2.0 * l) * th.sin() + 3.0 / (m * l * l) * u) * dt)
                .clamp(-8.0, 8.0);
            self.th[i] = th + thdot * dt;
            self.thdot[i] = thdot;
            self.t[i] += 1;
            self.ret[i] -= cost;
            let truncated = self.t[i] >= Self::HORIZON;
            tr.rewards.push(-cost as f32);
            tr.terminated.push(false);
            tr.truncated.push(truncated);
            if truncated {
                tr.final_obs.push(Some(self.obs_one(i).to_vec()));
                tr.episodes.push((self.ret[i], self.t[i]));
                self.reset_one(i);
            } else {
                tr.final_obs.push(None);
            }
        }
        tr.obs = self.all_obs();
        Ok(tr)
    }
}
