//! What the learners keep between collecting and updating: PPO's
//! [`RolloutBuffer`] (filled a step at a time) and the [`Rollout`] it
//! becomes, the [`ExternalEpisode`] an on-policy learner takes in (the ES's
//! episodes, eeppo_reuse), and SAC's [`ReplayBuffer`].

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::gae::gae;

/// A collected rollout, flattened time-major: normalised observations,
/// actions, their log-probabilities and values, GAE advantages and returns.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Rollout {
    pub obs: Vec<f32>,
    pub actions: Vec<f32>,
    pub logp: Vec<f32>,
    pub values: Vec<f32>,
    pub advantages: Vec<f32>,
    pub returns: Vec<f32>,
}

impl Rollout {
    /// Transitions held.
    pub fn len(&self) -> usize {
        self.logp.len()
    }

    pub fn is_empty(&self) -> bool {
        self.logp.is_empty()
    }

    /// `other`'s transitions after this one's.
    pub fn append(&mut self, other: Rollout) {
        self.obs.extend(other.obs);
        self.actions.extend(other.actions);
        self.logp.extend(other.logp);
        self.values.extend(other.values);
        self.advantages.extend(other.advantages);
        self.returns.extend(other.returns);
    }
}

/// PPO's rollout while it is collected: one step of every environment at a
/// time, time-major (index = step * num_envs + env), until `finish` turns
/// it into a [`Rollout`] with GAE's advantages and returns.
#[derive(Debug, Clone)]
pub struct RolloutBuffer {
    num_envs: usize,
    obs: Vec<f32>,
    actions: Vec<f32>,
    logp: Vec<f32>,
    values: Vec<f32>,
    rewards: Vec<f32>,
    terminated: Vec<bool>,
    truncated: Vec<bool>,
    truncation_values: Vec<f32>,
}

/// One step of every environment, as [`RolloutBuffer::push`] takes it.
pub struct Step<'a> {
    /// The normalised observations the actions were taken in.
    pub obs: &'a [f32],
    pub actions: &'a [f32],
    /// Log-probabilities of the actions under the collecting policy.
    pub logp: &'a [f32],
    /// V of each observation.
    pub values: &'a [f32],
    /// Rewards, as the update sees them (scaled where normalised).
    pub rewards: &'a [f32],
    pub terminated: &'a [bool],
    pub truncated: &'a [bool],
    /// V of the final observation of an episode cut by the time limit (0
    /// elsewhere): its bootstrap.
    pub truncation_values: &'a [f32],
}

impl RolloutBuffer {
    /// An empty buffer with room for `steps` steps.
    pub fn new(steps: usize, num_envs: usize, obs_dim: usize, action_dim: usize) -> Self {
        let k = steps * num_envs;
        Self {
            num_envs,
            obs: Vec::with_capacity(k * obs_dim),
            actions: Vec::with_capacity(k * action_dim),
            logp: Vec::with_capacity(k),
            values: Vec::with_capacity(k),
            rewards: Vec::with_capacity(k),
            terminated: Vec::with_capacity(k),
            truncated: Vec::with_capacity(k),
            truncation_values: Vec::with_capacity(k),
        }
    }

    pub fn push(&mut self, step: Step<'_>) {
        self.obs.extend_from_slice(step.obs);
        self.actions.extend_from_slice(step.actions);
        self.logp.extend_from_slice(step.logp);
        self.values.extend_from_slice(step.values);
        self.rewards.extend_from_slice(step.rewards);
        self.terminated.extend_from_slice(step.terminated);
        self.truncated.extend_from_slice(step.truncated);
        self.truncation_values
            .extend_from_slice(step.truncation_values);
    }

    /// The rollout, its advantages and returns from GAE (`gae`), with
    /// `last_values` = V of each environment's observation after the last
    /// step.
    pub fn finish(self, last_values: &[f32], gamma: f64, lambda: f64) -> Rollout {
        let (advantages, returns) = gae(
            self.num_envs,
            &self.rewards,
            &self.values,
            &self.terminated,
            &self.truncated,
            &self.truncation_values,
            last_values,
            gamma,
            lambda,
        );
        Rollout {
            obs: self.obs,
            actions: self.actions,
            logp: self.logp,
            values: self.values,
            advantages,
            returns,
        }
    }
}

/// One episode collected outside an on-policy learner's own environments
/// with its stochastic policy (`Learner::sample`): raw observations, the actions
/// sampled, rewards, and how it ended.
#[derive(Debug, Clone, Default)]
pub struct ExternalEpisode {
    pub obs: Vec<Vec<f32>>,
    pub actions: Vec<Vec<f32>>,
    pub rewards: Vec<f32>,
    /// Ended by a termination (no bootstrap).
    pub terminated: bool,
    /// The observation after the last step, for the bootstrap of a
    /// truncated episode.
    pub final_obs: Vec<f32>,
}

/// A bounded ring buffer of transitions as f32 rows:
/// [obs, action, reward, next_obs, terminated].
#[derive(Debug, Clone)]
pub struct ReplayBuffer {
    pub obs_dim: usize,
    pub action_dim: usize,
    pub capacity: usize,
    /// The rows, flat, in ring order; `len` of them hold transitions and
    /// `next` is the one written next (a checkpoint keeps all three).
    pub(crate) data: Vec<f32>,
    pub(crate) len: usize,
    pub(crate) next: usize,
}

impl ReplayBuffer {
    pub fn new(obs_dim: usize, action_dim: usize, capacity: usize) -> Self {
        Self {
            obs_dim,
            action_dim,
            capacity,
            data: Vec::new(),
            len: 0,
            next: 0,
        }
    }

    /// The stored rows, flat (`len` rows of `row_width` values, in ring
    /// order).
    pub fn as_slice(&self) -> &[f32] {
        &self.data
    }

    pub fn row_width(&self) -> usize {
        2 * self.obs_dim + self.action_dim + 2
    }

    /// Bytes the buffer holds when full.
    pub fn full_bytes(&self) -> usize {
        self.capacity * self.row_width() * std::mem::size_of::<f32>()
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    pub fn push(
        &mut self,
        obs: &[f32],
        action: &[f32],
        reward: f32,
        next_obs: &[f32],
        terminated: bool,
    ) {
        let w = self.row_width();
        if self.data.len() < self.capacity * w && self.next * w == self.data.len() {
            self.data.resize((self.next + 1) * w, 0.0);
        }
        let row = &mut self.data[self.next * w..(self.next + 1) * w];
        let (o, rest) = row.split_at_mut(self.obs_dim);
        o.copy_from_slice(obs);
        let (a, rest) = rest.split_at_mut(self.action_dim);
        a.copy_from_slice(action);
        rest[0] = reward;
        rest[1..1 + self.obs_dim].copy_from_slice(next_obs);
        rest[1 + self.obs_dim] = if terminated { 1.0 } else { 0.0 };
        self.next = (self.next + 1) % self.capacity;
        self.len = (self.len + 1).min(self.capacity);
    }

    /// A batch of rows (batch x width), drawn with replacement.
    pub(crate) fn sample(&self, batch: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
        let w = self.row_width();
        let mut rows = Vec::with_capacity(batch * w);
        for _ in 0..batch {
            let i = rng.gen_range(0..self.len);
            rows.extend_from_slice(&self.data[i * w..(i + 1) * w]);
        }
        rows
    }
}
