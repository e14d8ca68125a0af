//! `GaitEnv`: the paper's MDP on one quadruped's world (the A1's in the paper; sec. 1.2-1.3, 2.1).

use crate::robot::MOTORS;
use std::sync::Arc;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::config::{EnvConfig, EnvLayer, Start};
use super::etgrl::{EtgrlMemory, EtgrlView, SENSOR_DT};
use super::observation::{observe, OBS_DIM};
use super::reward::{reward, RewardInput, RewardTerms};
pub use super::termination::{fall_reason, posture_fall, EndReason};
use crate::robot::{Quadruped, QuadrupedSim, RobotState};
use crate::sim::SimError;

/// A source of the 12-D joint-offset signal at time t since reset (the FTG).
pub trait TrajectoryGenerator: Send + Sync {
    /// Joint offsets from the robot's standing pose at time t.
    fn joint_offsets(&self, t: f64, robot: &Quadruped) -> [f64; MOTORS];
}

#[derive(Debug, thiserror::Error)]
pub enum EnvError {
    #[error("environment {env}, step {step}: action has {got} values, expected 12")]
    ActionLength { env: usize, step: usize, got: usize },
    #[error("environment {env}, step {step}: action {index} is {value} (not finite)")]
    NonFiniteAction {
        env: usize,
        step: usize,
        index: usize,
        value: f64,
    },
    #[error("environment {env}, step {step}: {source}")]
    Sim {
        env: usize,
        step: usize,
        source: SimError,
    },
    #[error("invalid environment config: {0}")]
    Config(#[from] crate::check::ConfigError),
    /// A call out of order or of the wrong size (step before reset, an
    /// action count that is not the environment count), or an internal
    /// inconsistency.
    #[error("{0}")]
    Usage(String),
}

/// The outcome of one control step.
#[derive(Debug, Clone)]
pub struct Step {
    pub obs: [f64; OBS_DIM],
    /// Total reward (scaled).
    pub reward: f64,
    /// Weighted terms before scaling.
    pub terms: RewardTerms,
    /// A fall: learners must not bootstrap.
    pub terminated: bool,
    /// The time limit: learners bootstrap from `obs`.
    pub truncated: bool,
    pub end: Option<EndReason>,
}

pub struct GaitEnv {
    pub config: EnvConfig,
    /// Index in its VecEnv (for error messages).
    pub index: usize,
    sim: QuadrupedSim,
    generator: Option<Arc<dyn TrajectoryGenerator>>,
    rng: ChaCha8Rng,
    step_count: usize,
    state: RobotState,
    ftg: [f64; MOTORS],
    base_history: Vec<[f64; 3]>,
    collisions: usize,
    /// The etgrl layer's sensor and reward memory, and its last observation.
    etgrl: Option<EtgrlMemory>,
    etgrl_obs: [f64; OBS_DIM],
}

impl GaitEnv {
    /// Builds the world; call `reset` before stepping.
    pub fn new(
        config: EnvConfig,
        a1: Arc<Quadruped>,
        seed: u64,
        index: usize,
    ) -> Result<Self, EnvError> {
        config.check().map_err(EnvError::Config)?;
        let sim_error = |source| EnvError::Sim {
            env: index,
            step: 0,
            source,
        };
        let mut sim = QuadrupedSim::new(&config.sim, a1).map_err(sim_error)?;
        if config.layer == EnvLayer::Etgrl {
            sim.record_history().map_err(sim_error)?;
        }
        Ok(Self {
            config,
            index,
            sim,
            generator: None,
            rng: ChaCha8Rng::seed_from_u64(seed),
            step_count: 0,
            state: RobotState::default(),
            ftg: [0.0; 12],
            base_history: Vec::new(),
            collisions: 0,
            etgrl: None,
            etgrl_obs: [0.0; OBS_DIM],
        })
    }

    /// Loads the robot the config's simulation names.
    pub fn from_config(config: EnvConfig, seed: u64) -> Result<Self, EnvError> {
        let a1 = Quadruped::load(&config.sim).map_err(|source| EnvError::Sim {
            env: 0,
            step: 0,
            source,
        })?;
        Self::new(config, Arc::new(a1), seed, 0)
    }

    /// Restarts the environment's own stream (the training starts' draws)
    /// from `seed`, as `new` seeds it (gymnasium's `reset(seed=...)`).
    pub fn reseed(&mut self, seed: u64) {
        self.rng = ChaCha8Rng::seed_from_u64(seed);
    }

    pub fn set_generator(&mut self, generator: Option<Arc<dyn TrajectoryGenerator>>) {
        self.generator = generator;
    }

    pub fn control_dt(&self) -> f64 {
        self.config.sim.control_dt()
    }

    pub fn steps_in_episode(&self) -> usize {
        self.step_count
    }

    pub fn state(&self) -> &RobotState {
        &self.state
    }

    pub fn sim(&self) -> &QuadrupedSim {
        &self.sim
    }

    /// The current FTG joint offsets (zero without a generator).
    pub fn ftg_signal(&self) -> [f64; MOTORS] {
        self.ftg
    }

    fn sim_err(&self, source: SimError) -> EnvError {
        EnvError::Sim {
            env: self.index,
            step: self.step_count,
            source,
        }
    }

    fn refresh(&mut self) -> Result<(), EnvError> {
        self.state = self.sim.state().map_err(|e| self.sim_err(e))?;
        let t = self.step_count as f64 * self.control_dt();
        self.ftg = self
            .generator
            .as_ref()
            .map(|g| g.joint_offsets(t, &self.sim.quadruped))
            .unwrap_or([0.0; 12]);
        let feet: std::collections::HashSet<usize> =
            self.sim.quadruped.foot_links.iter().copied().collect();
        let n = self.sim.quadruped.model.links.len();
        self.collisions = (0..n)
            .filter(|k| !feet.contains(k) && self.state.link_contacts[*k] > 0)
            .count();
        Ok(())
    }

    pub fn observation(&self) -> [f64; OBS_DIM] {
        if self.config.layer == EnvLayer::Etgrl {
            return self.etgrl_obs;
        }
        let mut obs = [0.0; OBS_DIM];
        let pose = self.sim.quadruped.default_pose();
        observe(
            &self.state,
            &self.ftg,
            self.config.observation,
            pose,
            &mut obs,
        );
        obs
    }

    /// Back to the origin in the default pose (plus the seeded training
    /// perturbation of the joints, `initial_joint_noise`), or from a start
    /// drawn from `training_starts`.
    pub fn reset(&mut self) -> Result<[f64; OBS_DIM], EnvError> {
        if let Some(starts) = self.config.training_starts {
            let start = Start::draw(&starts, &mut self.rng);
            return self.reset_from(&start);
        }
        let noise = self.config.initial_joint_noise;
        let mut start = Start::nominal();
        if noise > 0.0 {
            for v in start.joint_offsets.iter_mut() {
                *v = self.rng.gen_range(-noise..=noise);
            }
        }
        self.reset_from(&start)
    }

    /// Back to the origin from a given start (held-out evaluations, the ES).
    pub fn reset_from(&mut self, start: &Start) -> Result<[f64; OBS_DIM], EnvError> {
        let pose = self.sim.quadruped.default_pose();
        let q: [f64; MOTORS] = std::array::from_fn(|i| pose[i] + start.joint_offsets[i]);
        self.step_count = 0;
        let etgrl = self.config.layer == EnvLayer::Etgrl;
        // MetaGym's soft reset keeps Bullet's contact manifolds.
        self.sim
            .reset_to(&q, start.yaw, start.base_velocity, !etgrl)
            .map_err(|e| self.sim_err(e))?;
        self.refresh()?;
        self.base_history.clear();
        if etgrl {
            let view = self.etgrl_view()?;
            let window = self.config.termination.stuck_window;
            let mut memory = EtgrlMemory::reset(&self.state, &view, window);
            // RewardShaping.reset: one zero-action step; its observation is
            // the episode's first, its clock does not count.
            let targets = self.targets(&[0.0; 12]);
            self.sim
                .control_step(&targets)
                .map_err(|e| self.sim_err(e))?;
            self.refresh()?;
            let view = self.etgrl_view()?;
            self.etgrl_obs = memory.observe(
                &self.state,
                &view,
                &self.ftg,
                self.control_dt(),
                self.config.observation,
                self.sim.quadruped.default_pose(),
            );
            self.etgrl = Some(memory);
        }
        Ok(self.observation())
    }

    /// What the etgrl layer's sensors read now.
    fn etgrl_view(&self) -> Result<EtgrlView, EnvError> {
        let latency = self.config.sim.control_latency;
        let delayed = self.sim.delayed_observation(latency).ok_or_else(|| {
            EnvError::Usage("the etgrl layer needs the sensor history (internal error)".into())
        })?;
        Ok(EtgrlView::new(
            &self.state,
            &delayed,
            &self.sim.quadruped,
            self.control_dt(),
        ))
    }

    /// Joint targets for a policy action: default pose + FTG offset +
    /// clip(action, -1, 1) x residual bound.
    /// (etgrl: default pose + (residual + FTG offset), MetaGym's order of
    /// additions.)
    pub fn targets(&self, action: &[f64; MOTORS]) -> [f64; MOTORS] {
        let bound = self.config.residual_bound;
        let pose = self.sim.quadruped.default_pose();
        std::array::from_fn(|i| {
            let residual = action[i].clamp(-1.0, 1.0) * bound;
            match self.config.layer {
                EnvLayer::Gaitlab => pose[i] + self.ftg[i] + residual,
                EnvLayer::Etgrl => pose[i] + (residual + self.ftg[i]),
            }
        })
    }

    fn check_action(&self, action: &[f64]) -> Result<[f64; MOTORS], EnvError> {
        if action.len() != 12 {
            return Err(EnvError::ActionLength {
                env: self.index,
                step: self.step_count,
                got: action.len(),
            });
        }
        if let Some((index, &value)) = action.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(EnvError::NonFiniteAction {
                env: self.index,
                step: self.step_count,
                index,
                value,
            });
        }
        Ok(std::array::from_fn(|i| action[i]))
    }

    fn fall(&self) -> Option<EndReason> {
        fall_reason(&self.config.termination, &self.state, &self.base_history)
    }

    /// One control step with a policy action in [-1, 1]^12 (clipped).
    pub fn step(&mut self, action: &[f64]) -> Result<Step, EnvError> {
        let action = self.check_action(action)?;
        let targets = self.targets(&action);
        let previous_base = self.state.base.position;
        let previous_feet = self.state.foot_position;
        let energy = self
            .sim
            .control_step(&targets)
            .map_err(|e| self.sim_err(e))?;
        self.step_count += 1;
        self.refresh()?;
        self.base_history.push(self.state.base.position);
        if self.config.layer == EnvLayer::Etgrl {
            return self.etgrl_step();
        }
        let fall = self.fall();
        let terms = reward(
            &self.config.reward,
            &RewardInput {
                state: &self.state,
                previous_base,
                previous_feet,
                control_dt: self.control_dt(),
                energy,
                collisions: self.collisions,
                terminated: fall.is_some(),
            },
        );
        Ok(self.outcome(self.observation(), terms, fall))
    }

    /// The rest of a step in the etgrl layer: MetaGym's sensors, then
    /// RewardShaping's reward and terminate on what they read.
    fn etgrl_step(&mut self) -> Result<Step, EnvError> {
        let view = self.etgrl_view()?;
        let (dt, mode) = (self.control_dt(), self.config.observation);
        let t = &self.config.termination;
        let memory = self
            .etgrl
            .as_mut()
            .ok_or_else(|| EnvError::Usage("step before reset".into()))?;
        let pose = self.sim.quadruped.default_pose();
        let obs = memory.observe(&self.state, &view, &self.ftg, dt, mode, pose);
        let foot_z = view.foot_base.map(|f| f[2]);
        let fall = posture_fall(t, view.up_z, foot_z, view.rpy[2]).or_else(|| {
            memory
                .stuck(self.step_count, t.stuck_std)
                .then_some(EndReason::Stuck)
        });
        let mut seen = self.state;
        seen.rpy = view.rpy;
        seen.foot_position = view.foot_world;
        let terms = reward(
            &self.config.reward,
            &RewardInput {
                state: &seen,
                previous_base: memory.last_basepose,
                previous_feet: memory.last_feet,
                control_dt: SENSOR_DT,
                energy: view.energy,
                collisions: view.bad_contacts,
                terminated: fall.is_some(),
            },
        );
        memory.advance(&self.state, &view);
        self.etgrl_obs = obs;
        Ok(self.outcome(obs, terms, fall))
    }

    fn outcome(&self, obs: [f64; OBS_DIM], terms: RewardTerms, fall: Option<EndReason>) -> Step {
        let terminated = fall.is_some();
        let truncated = !terminated && self.step_count >= self.config.episode_steps;
        Step {
            obs,
            reward: self.config.reward.scale * terms.sum(),
            terms,
            terminated,
            truncated,
            end: fall.or(if truncated {
                Some(EndReason::TimeLimit)
            } else {
                None
            }),
        }
    }
}
