//! One interface over the learners: the runner, the evaluation and render
//! drive a `dyn Learner` and never name PPO or SAC. A learner is one file
//! implementing the trait plus one line in `LEARNERS`; its checkpoints carry
//! its name (`state.json` "learner"), and `load` picks the learner by it.

use std::path::Path;

use rand_chacha::ChaCha8Rng;

use super::checkpoint;
use super::ppo::ExternalEpisode;
use super::vec_env::VecEnvironment;
use super::{Ppo, RlError, Sac, R};

/// What the runner needs of a learner.
pub trait Learner: Send + Sync {
    /// The name written into its checkpoints and looked up in `LEARNERS`.
    fn kind(&self) -> &'static str;
    /// Environment steps learnt from so far.
    fn steps(&self) -> u64;
    /// (Re)starts the environments of a run from `seed`.
    fn begin(&mut self, env: &mut dyn VecEnvironment, seed: u64) -> R<()>;
    /// One unit of collection and update: a PPO iteration, a SAC step.
    fn advance(&mut self, env: &mut dyn VecEnvironment) -> R<()>;
    /// The deterministic action (the mean, squashed where the learner
    /// squashes) for a raw observation.
    fn act(&self, obs: &[f32]) -> R<Vec<f32>>;
    /// A sampled action from the caller's stream, for data that joins an
    /// update (eeppo_reuse's ES episodes); on-policy learners only.
    fn sample(&self, _obs: &[f32], _rng: &mut ChaCha8Rng) -> R<Vec<f32>> {
        Err(self.unsupported("sampling actions for outside episodes"))
    }
    /// Queues an outside episode for the next update; on-policy learners
    /// only.
    fn add_external_episode(&mut self, _episode: &ExternalEpisode) -> R<()> {
        Err(self.unsupported("outside episodes (ES experience reuse)"))
    }
    /// Writes a checkpoint (atomically) with the caller's `extra` state.
    fn save(&self, dir: &Path, extra: serde_json::Value) -> R<()>;
    /// Writes what acting needs and nothing more (no optimiser moments, no
    /// replay buffer): the compact final policy a results page keeps.
    fn save_policy(&self, dir: &Path, extra: serde_json::Value) -> R<()>;

    #[doc(hidden)]
    fn unsupported(&self, what: &str) -> RlError {
        RlError::Shape(format!("{}: {what} is not supported", self.kind()))
    }
}

/// A loaded learner and the caller's `extra` state saved with it.
pub type Loaded = (Box<dyn Learner>, serde_json::Value);

/// A learner as the registry knows it: its name and how to read its
/// checkpoints (`num_envs` is the environment count a resumed run uses).
pub struct Registration {
    pub kind: &'static str,
    pub load: fn(&Path, usize) -> R<Loaded>,
}

/// Every learner gaitlab has.
pub const LEARNERS: &[Registration] = &[
    Registration {
        kind: "ppo",
        load: |dir, n| Ppo::load(dir, n).map(|(l, e)| (Box::new(l) as Box<dyn Learner>, e)),
    },
    Registration {
        kind: "sac",
        load: |dir, n| Sac::load(dir, n).map(|(l, e)| (Box::new(l) as Box<dyn Learner>, e)),
    },
];

/// Loads a checkpoint (or a compact final policy) with the learner that
/// wrote it; returns it and the caller's `extra` state.
pub fn load(dir: &Path, num_envs: usize) -> R<Loaded> {
    let kind = checkpoint::learner_of(dir)?;
    let registration = LEARNERS.iter().find(|r| r.kind == kind).ok_or_else(|| {
        RlError::checkpoint(
            dir,
            format!(
                "written by learner '{kind}', which this gaitlab does not have (it has: {})",
                LEARNERS
                    .iter()
                    .map(|r| r.kind)
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        )
    })?;
    (registration.load)(dir, num_envs)
}

impl Learner for Ppo {
    fn kind(&self) -> &'static str {
        "ppo"
    }
    fn steps(&self) -> u64 {
        self.global_step
    }
    fn begin(&mut self, env: &mut dyn VecEnvironment, seed: u64) -> R<()> {
        Ppo::begin(self, env, seed)
    }
    fn advance(&mut self, env: &mut dyn VecEnvironment) -> R<()> {
        if self.policy_only {
            return Err(self.unsupported("training a compact final policy"));
        }
        self.iterate(env).map(|_| ())
    }
    fn act(&self, obs: &[f32]) -> R<Vec<f32>> {
        self.act_deterministic(obs)
    }
    fn sample(&self, obs: &[f32], rng: &mut ChaCha8Rng) -> R<Vec<f32>> {
        self.sample_action(obs, rng)
    }
    fn add_external_episode(&mut self, episode: &ExternalEpisode) -> R<()> {
        Ppo::add_external_episode(self, episode)
    }
    fn save(&self, dir: &Path, extra: serde_json::Value) -> R<()> {
        Ppo::save(self, dir, extra)
    }
    fn save_policy(&self, dir: &Path, extra: serde_json::Value) -> R<()> {
        Ppo::save_policy(self, dir, extra)
    }
}

impl Learner for Sac {
    fn kind(&self) -> &'static str {
        "sac"
    }
    fn steps(&self) -> u64 {
        self.global_step
    }
    fn begin(&mut self, env: &mut dyn VecEnvironment, seed: u64) -> R<()> {
        Sac::begin(self, env, seed)
    }
    fn advance(&mut self, env: &mut dyn VecEnvironment) -> R<()> {
        if self.policy_only {
            return Err(self.unsupported("training a compact final policy"));
        }
        self.step(env).map(|_| ())
    }
    fn act(&self, obs: &[f32]) -> R<Vec<f32>> {
        self.act_deterministic(obs)
    }
    fn save(&self, dir: &Path, extra: serde_json::Value) -> R<()> {
        Sac::save(self, dir, extra)
    }
    fn save_policy(&self, dir: &Path, extra: serde_json::Value) -> R<()> {
        Sac::save_policy(self, dir, extra)
    }
}
