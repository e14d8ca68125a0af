//! One interface over the learners: the runner, the evaluation and render
//! drive a `dyn Learner` and never name PPO or SAC. A learner is one folder
//! (the trait, its `Hyperparameters`, its `REGISTRATION`; `sac/` is the one
//! to copy) plus its name in `learners!` (src/rl/mod.rs); its checkpoints
//! carry its name (`state.json` "learner"), and `load` picks the learner by
//! it.

use crate::check::ConfigError;
use std::path::Path;

use rand_chacha::ChaCha8Rng;
use serde::{de::DeserializeOwned, Serialize};

use super::checkpoint;
use super::export::PolicyExport;
use super::storage::ExternalEpisode;
use super::vec_env::VecEnvironment;
use super::{RlError, R};

/// A learner's scalars after one `advance`, each as (tag, value); the tag
/// names the quantity once, for every log that shows it (`ppo/approx_kl`).
pub type Metrics = Vec<(&'static str, f64)>;

/// What the runner needs of a learner.
pub trait Learner: Send + Sync {
    /// The name written into its checkpoints and looked up in `LEARNERS`.
    fn kind(&self) -> &'static str;
    /// Environment steps learnt from so far.
    fn steps(&self) -> u64;
    /// (Re)starts the environments of a run from `seed`.
    fn begin(&mut self, env: &mut dyn VecEnvironment, seed: u64) -> R<()>;
    /// One unit of collection and update: a PPO iteration, a SAC step;
    /// returns what the update measured (empty before any update).
    fn advance(&mut self, env: &mut dyn VecEnvironment) -> R<Metrics>;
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
    /// Refits the value function to `rollouts` rollouts of the current
    /// policy, leaving the policy as it is and counting no learner steps
    /// (after an ES phase moved the generator); on-policy learners only.
    fn refit_critic(&mut self, _env: &mut dyn VecEnvironment, _rollouts: usize) -> R<CriticRefit> {
        Err(self.unsupported("refitting a critic"))
    }
    /// Writes a checkpoint (atomically) with the caller's `extra` state.
    fn save(&self, dir: &Path, extra: serde_json::Value) -> R<()>;
    /// Writes what acting needs and nothing more (no optimiser moments, no
    /// replay buffer): the compact final policy a results page keeps.
    fn save_policy(&self, dir: &Path, extra: serde_json::Value) -> R<()>;

    /// The deterministic policy as plain arrays (`gaitlab export`).
    fn export(&self) -> R<PolicyExport> {
        Err(self.unsupported("exporting its policy"))
    }

    #[doc(hidden)]
    fn unsupported(&self, what: &str) -> RlError {
        RlError::Shape(format!("{}: {what} is not supported", self.kind()))
    }
}

/// What a critic refit did: its environment steps, and the value loss
/// over its first pass, over its last, and over every pass on its first
/// rollout (the measure PPO's update reports, `ppo/value_loss`: the mean
/// over its passes on one rollout).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CriticRefit {
    pub env_steps: u64,
    pub first_value_loss: f64,
    pub last_value_loss: f64,
    pub first_rollout_value_loss: f64,
}

/// A loaded learner and the caller's `extra` state saved with it.
pub type Loaded = (Box<dyn Learner>, serde_json::Value);

/// A learner's hyperparameters: the section of an experiment file named by
/// its kind (`ppo:`, `sac:`), every key with a default.
pub trait Hyperparameters: Serialize + DeserializeOwned + Default {
    /// Refuses values the learner cannot run with, naming the key as
    /// `KIND.key` and the accepted range.
    fn check(&self) -> Result<(), ConfigError>;
}

/// What a new learner is built for.
#[derive(Debug, Clone, Copy)]
pub struct Shape {
    pub obs_dim: usize,
    pub action_dim: usize,
    pub num_envs: usize,
    pub seed: u64,
    /// The job's budget (environment steps over all environments).
    pub total_steps: u64,
}

/// A learner as the registry knows it. A new learner is one folder with its
/// `Learner` implementation, its `Hyperparameters` and a `REGISTRATION`,
/// plus its name in `learners!` (src/rl/mod.rs); experiments then accept
/// its section and its arms (`experiment::Algorithm`) with no other change.
pub struct Registration {
    /// The name in checkpoints and of its experiment-file section.
    pub kind: &'static str,
    /// Learns from outside episodes (`Learner::add_external_episode`), so
    /// it can run an arm that reuses the ES's experience.
    pub on_policy: bool,
    /// Reads its section as written (absent: null), refusing unknown keys
    /// and bad values; returns it complete, every default filled in.
    pub read: fn(Section) -> Result<Section, ConfigError>,
    /// A new learner from a complete section.
    pub build: fn(&Section, Shape) -> R<Box<dyn Learner>>,
    /// Bytes a job of it holds at its peak beyond its environments
    /// (networks, optimiser moments, buffers), for the memory check.
    pub memory_bytes: fn(&Section, Shape) -> u64,
    /// The section's key that sets most of that memory, named when a job
    /// does not fit (empty when none does).
    pub memory_key: &'static str,
    /// Learner steps per second on one core, the slowest measured: what
    /// the Slurm script's `--time` and `--signal` lead are planned from.
    pub steps_per_second: f64,
    /// Reads its checkpoints (`num_envs` is the environment count a
    /// resumed run uses).
    pub load: fn(&Path, usize) -> R<Loaded>,
}

/// A learner's section of an experiment file, as YAML.
pub type Section = serde_yaml_ng::Value;

/// A YAML error's message without its position: a section is read from a
/// value already parsed, where positions mean nothing.
fn without_position(e: serde_yaml_ng::Error) -> String {
    let text = e.to_string();
    match text.find(" at line ") {
        Some(i) => text[..i].to_string(),
        None => text,
    }
}

/// `Registration::read` for a learner whose section is `C`.
pub fn read_section<C: Hyperparameters>(
    kind: &str,
    section: Section,
) -> Result<Section, ConfigError> {
    let c: C = if section.is_null() {
        C::default()
    } else {
        serde_yaml_ng::from_value(section.clone()).map_err(|e| {
            // Name the key: the first one that fails on its own (every key
            // has a default).
            let alone = section.as_mapping().and_then(|m| {
                m.iter().find_map(|(k, v)| {
                    let mut one = serde_yaml_ng::Mapping::new();
                    one.insert(k.clone(), v.clone());
                    serde_yaml_ng::from_value::<C>(Section::Mapping(one))
                        .err()
                        .map(|e| {
                            let key = format!("{kind}.{}", k.as_str().unwrap_or("?"));
                            let message = format!("{key}: {}", without_position(e));
                            ConfigError::new(key, message)
                        })
                })
            });
            alone.unwrap_or_else(|| {
                ConfigError::new(kind, format!("{kind}: {}", without_position(e)))
            })
        })?
    };
    c.check()?;
    serde_yaml_ng::to_value(&c).map_err(|e| ConfigError::new(kind, format!("{kind}: {e}")))
}

/// A complete section as its learner's `C` (for `Registration::build`).
pub fn section_as<C: Hyperparameters>(kind: &str, section: &Section) -> R<C> {
    serde_yaml_ng::from_value(section.clone())
        .map_err(|e| RlError::Shape(format!("{kind} hyperparameters: {e}")))
}

/// Weights and biases of an MLP `inputs -> hidden... -> outputs`.
pub fn mlp_params(hidden: &[usize], inputs: usize, outputs: usize) -> u64 {
    let mut sizes = vec![inputs as u64];
    sizes.extend(hidden.iter().map(|&h| h as u64));
    sizes.push(outputs as u64);
    sizes.windows(2).map(|w| (w[0] + 1) * w[1]).sum()
}

pub use super::LEARNERS;

/// The registered learner of `kind`.
pub fn registration(kind: &str) -> Option<&'static Registration> {
    LEARNERS.iter().find(|r| r.kind == kind)
}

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
