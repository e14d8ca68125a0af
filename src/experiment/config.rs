//! Experiment files: which algorithms, seeds and budgets, and every learner,
//! environment and FTG setting. Unknown keys are errors naming the key and
//! the file.

use super::error::{ExperimentError, Result};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::algorithm::Algorithm;
use super::evaluation::EvaluationConfig;
use super::job_dir::Job;
use crate::env::EnvConfig;
use crate::ftg::es::EsConfig;
use crate::ftg::FtgConfig;
use crate::rl::learner::Section;

/// When the ES runs inside EEPPO and SAC-ETG.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EsSchedule {
    /// Learner steps between ES phases (ETG-RL: 5e4).
    pub every_steps: u64,
    /// ES iterations per phase (ETG-RL: 10).
    pub iterations: usize,
    /// No ES phase before this many learner steps (ETG-RL: after warm-up).
    pub start_steps: u64,
    /// No ES phase in a job's last this many learner steps, so that PPO has
    /// updated the policy under the final generator before the final
    /// evaluation (issue 26's protocol for every new block: 50 000). 0 (the
    /// default, and what every block before issue 26 ran): phases up to the
    /// end, the last one just before the final evaluation (ETG-RL's ES has
    /// no end).
    #[serde(skip_serializing_if = "crate::io::is_default")]
    pub final_ppo_steps: u64,
    /// Whether an ES phase's generator replaces the one PPO trains with
    /// (true, the paper's). false is the placebo of issue 26's mechanism
    /// test: the ES runs, scores and evolves as usual, with the current
    /// policy, and PPO keeps the prior generator throughout.
    #[serde(skip_serializing_if = "is_true")]
    pub apply: bool,
    /// No ES phase once the last held-out evaluation's success rate is at
    /// least this (issue 26's remedy: stop moving the generator under a
    /// policy that walks); absent: the ES runs to the end.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stop_at_success: Option<f64>,
    /// After every ES phase, before PPO resumes: this many rollouts of
    /// `ppo.num_steps` per environment with the current policy under the
    /// new generator, each followed by `ppo.update_epochs` value-only
    /// passes (issue 26's remedy for a critic left with the old
    /// generator's values; the issue's own example). The policy, its
    /// normalising statistics and the learner-step count are untouched. 0
    /// (the default, and every block before it): none.
    #[serde(skip_serializing_if = "crate::io::is_default")]
    pub refit_critic: usize,
}

fn is_true(v: &bool) -> bool {
    *v
}

impl EsSchedule {
    /// Whether an ES phase may start at `steps` of a `total`-step job,
    /// after an evaluation with held-out success `success` (None: none yet).
    pub fn allows_phase_at(&self, steps: u64, total: u64, success: Option<f64>) -> bool {
        let before_end =
            self.final_ppo_steps == 0 || steps.saturating_add(self.final_ppo_steps) <= total;
        let still_learning = match (self.stop_at_success, success) {
            (Some(threshold), Some(s)) => s < threshold,
            _ => true,
        };
        before_end && still_learning
    }
}

impl Default for EsSchedule {
    fn default() -> Self {
        Self {
            every_steps: 50_000,
            iterations: 10,
            start_steps: 0,
            final_ppo_steps: 0,
            apply: true,
            stop_at_success: None,
            refit_critic: 0,
        }
    }
}

/// The longest experiment name (a directory name; Linux allows 255 bytes).
pub const MAX_NAME_BYTES: usize = 128;

/// The smallest `checkpoint_every` accepted (learner steps).
pub const MIN_CHECKPOINT_EVERY: u64 = 256;

/// An experiment file: its settings, and a section of hyperparameters for
/// each registered learner (`ppo:`, `sac:`; complete, defaults filled in,
/// written back where the learner sections always stood, after `env`).
#[derive(Debug, Clone, PartialEq)]
pub struct ExperimentConfig {
    pub settings: ExperimentSettings,
    /// Each registered learner's section, by its kind.
    pub learners: std::collections::BTreeMap<&'static str, Section>,
}

impl std::ops::Deref for ExperimentConfig {
    type Target = ExperimentSettings;
    fn deref(&self) -> &ExperimentSettings {
        &self.settings
    }
}

impl std::ops::DerefMut for ExperimentConfig {
    fn deref_mut(&mut self) -> &mut ExperimentSettings {
        &mut self.settings
    }
}

impl<'de> Deserialize<'de> for ExperimentConfig {
    /// The settings are read straight from the document, so their errors
    /// keep their key and line; the learner sections are set aside on the
    /// way and read by their learners.
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error;
        struct Visitor;
        impl<'de> serde::de::Visitor<'de> for Visitor {
            type Value = ExperimentConfig;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("an experiment file (a mapping of settings)")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                map: A,
            ) -> Result<Self::Value, A::Error> {
                let mut sections = std::collections::BTreeMap::new();
                let settings = ExperimentSettings::deserialize(
                    serde::de::value::MapAccessDeserializer::new(SetAside {
                        map,
                        sections: &mut sections,
                    }),
                )
                .map_err(|e| {
                    // serde lists the settings; the learner sections are
                    // keys too.
                    let message = e.to_string();
                    if !message.starts_with("unknown field") {
                        return e;
                    }
                    let kinds: Vec<&str> = crate::rl::learner::LEARNERS
                        .iter()
                        .map(|r| r.kind)
                        .collect();
                    let message = message.split(" at line ").next().unwrap_or(&message);
                    A::Error::custom(format!(
                        "{message}, or a learner's section: {}",
                        kinds.join(", ")
                    ))
                })?;
                let mut learners = std::collections::BTreeMap::new();
                for r in crate::rl::learner::LEARNERS {
                    let section = sections.remove(r.kind).unwrap_or(Section::Null);
                    learners.insert(r.kind, (r.read)(section).map_err(A::Error::custom)?);
                }
                Ok(ExperimentConfig { settings, learners })
            }
        }
        d.deserialize_map(Visitor)
    }
}

/// A settings mapping with the learner sections taken out as they pass.
struct SetAside<'s, A> {
    map: A,
    sections: &'s mut std::collections::BTreeMap<&'static str, Section>,
}

impl<'de, A: serde::de::MapAccess<'de>> serde::de::MapAccess<'de> for SetAside<'_, A> {
    type Error = A::Error;

    fn next_key_seed<K: serde::de::DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, A::Error> {
        use serde::de::IntoDeserializer;
        while let Some(key) = self.map.next_key::<String>()? {
            match crate::rl::learner::registration(&key) {
                Some(r) => {
                    let section: Section = self.map.next_value()?;
                    self.sections.insert(r.kind, section);
                }
                None => return seed.deserialize(key.into_deserializer()).map(Some),
            }
        }
        Ok(None)
    }

    fn next_value_seed<V: serde::de::DeserializeSeed<'de>>(
        &mut self,
        seed: V,
    ) -> Result<V::Value, A::Error> {
        self.map.next_value_seed(seed)
    }
}

impl Serialize for ExperimentConfig {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::Error;
        let settings = serde_yaml_ng::to_value(&self.settings).map_err(S::Error::custom)?;
        let Section::Mapping(settings) = settings else {
            return Err(S::Error::custom("experiment settings are not a mapping"));
        };
        let mut out = serde_yaml_ng::Mapping::new();
        for (key, value) in settings {
            let after_env = key.as_str() == Some("env");
            out.insert(key, value);
            if after_env {
                for (kind, section) in &self.learners {
                    out.insert(Section::from(*kind), section.clone());
                }
            }
        }
        out.serialize(s)
    }
}

impl ExperimentConfig {
    /// What a job of `algorithm` builds its learner for: the paper's
    /// observation and 12 motors, the file's environments, the job's budget.
    pub fn learner_shape(&self, algorithm: Algorithm, seed: u64) -> crate::rl::learner::Shape {
        crate::rl::learner::Shape {
            obs_dim: crate::env::OBS_DIM,
            action_dim: 12,
            num_envs: self.num_envs,
            seed,
            total_steps: self.total_steps_for(algorithm),
        }
    }

    /// The learner section of `kind` (complete).
    pub fn learner_section(&self, kind: &str) -> &Section {
        self.learners.get(kind).unwrap_or(&Section::Null)
    }
}

/// An experiment file's own settings (every key but the learner sections).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentSettings {
    /// Results go to `<results>/<name>/<algorithm>/seed<k>/`.
    pub name: String,
    #[serde(default = "default_results")]
    pub results: PathBuf,
    /// Where each finished job's compact results are copied (to be
    /// committed), and where the runner takes finished jobs from on a
    /// machine without `results/` (`archive.rs`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub archive: Option<PathBuf>,
    pub algorithms: Vec<Algorithm>,
    pub seeds: Vec<u64>,
    /// Learner environment steps per job (ES steps are counted apart).
    pub total_steps: u64,
    /// Per-algorithm budgets that replace `total_steps` for those
    /// algorithms (the sweep's SAC arms stop at 0.4 M, the paper's SAC
    /// convergence point, while the PPO family runs 1 M).
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub budgets: std::collections::BTreeMap<Algorithm, u64>,
    /// Parallel environments per job.
    #[serde(default = "default_num_envs")]
    pub num_envs: usize,
    /// Jobs run at once.
    #[serde(default = "default_jobs")]
    pub parallel_jobs: usize,
    /// Threads of one job (its environment workers, and its learner's
    /// actor/critic halves); unset: the machine's cores shared among the
    /// jobs running at once, so that a job alone uses every core. The
    /// numbers do not depend on it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub threads_per_job: Option<usize>,
    /// Evaluation (the held-out protocol, `evaluation`) every this many
    /// learner steps, and at the end.
    pub eval_every: u64,
    /// Checkpoint every this many learner steps. Part of what a run
    /// computes, not only of how it is kept: after every checkpoint the
    /// environments restart (so that a resumed run computes exactly what an
    /// uninterrupted one does), so two runs that differ only in
    /// `checkpoint_every` give different numbers.
    pub checkpoint_every: u64,
    #[serde(default)]
    pub env: EnvConfig,
    #[serde(default)]
    pub ftg: FtgConfig,
    #[serde(default)]
    pub es: EsConfig,
    #[serde(default)]
    pub es_schedule: EsSchedule,
    /// The evaluation protocol: held-out starts, the nominal start, success.
    #[serde(default)]
    pub evaluation: EvaluationConfig,
}

fn default_results() -> PathBuf {
    PathBuf::from("results")
}
fn default_num_envs() -> usize {
    4
}
fn default_jobs() -> usize {
    2
}

/// A job's budget has one source, the file's `total_steps` (or its
/// `budgets` entry); `ppo.total_steps` and `sac.total_steps` were once
/// accepted and then overridden by it, so an experiment file that sets them
/// is refused rather than silently not obeyed. (Configs that runs wrote
/// before then still carry them; they are read as stored results, not
/// through here.)
fn refuse_learner_budgets(value: &serde_yaml_ng::Value) -> Result<()> {
    for learner in ["ppo", "sac"] {
        if value
            .get(learner)
            .and_then(|l| l.get("total_steps"))
            .is_some()
        {
            return Err(ExperimentError::Invalid(format!(
                "{learner}.total_steps: a job's budget is the file's total_steps, or \
                 budgets: {{ALGORITHM: STEPS}} for one algorithm (PPO's learning-rate decay follows it); \
                 remove {learner}.total_steps"
            )));
        }
    }
    Ok(())
}

impl ExperimentConfig {
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = crate::io::read_yaml(path, "experiment file")?;
        Self::from_text(&text, path)
    }

    /// An experiment from YAML text (the Python package's `make`); `path`
    /// names it in errors.
    pub fn from_text(text: &str, path: &Path) -> Result<Self> {
        if text.len() as u64 > crate::io::MAX_YAML_BYTES {
            return Err(ExperimentError::file(
                "experiment file",
                path,
                format!("more than {} bytes", crate::io::MAX_YAML_BYTES),
            ));
        }
        crate::io::check_yaml_depth(text)
            .map_err(|e| ExperimentError::file("experiment file", path, e))?;
        // The file as written, for what the typed config cannot tell:
        // which keys it sets.
        let written: serde_yaml_ng::Value = serde_yaml_ng::from_str(text)
            .map_err(|e| ExperimentError::file("experiment file", path, e))?;
        refuse_learner_budgets(&written)
            .map_err(|e| ExperimentError::file("experiment file", path, e))?;
        let mut cfg: Self = serde_yaml_ng::from_str(text)
            .map_err(|e| ExperimentError::file("experiment file", path, e))?;
        cfg.fill_from_robot(&written)
            .map_err(|e| ExperimentError::file("experiment file", path, e))?;
        cfg.check()
            .map_err(|e| ExperimentError::file("experiment file", path, e))?;
        Ok(cfg)
    }

    /// What the file leaves out of the FTG's robot geometry comes from the
    /// robot it simulates: `ftg.nominal_feet` from the spec, `ftg.com_offset`
    /// from the URDF (the base link's inertial origin).
    fn fill_from_robot(&mut self, written: &serde_yaml_ng::Value) -> Result<()> {
        let given = |key: &str| written.get("ftg").and_then(|f| f.get(key)).is_some();
        let (feet, com) = (given("nominal_feet"), given("com_offset"));
        if feet && com {
            return Ok(());
        }
        let robot = crate::robot::Quadruped::load(&self.env.sim)?;
        if !feet {
            self.ftg.nominal_feet = robot.spec.nominal_feet;
        }
        if !com {
            self.ftg.com_offset = robot.com_offset;
        }
        Ok(())
    }

    /// Checks every section; the first error found is returned.
    pub fn check(&self) -> Result<()> {
        self.check_name()?;
        self.check_steps()?;
        self.check_parallelism()?;
        self.check_unique()?;
        self.check_es()?;
        self.env.check().map_err(|e| e.in_section("env"))?;
        self.ftg.check().map_err(|e| e.in_section("ftg"))?;
        self.evaluation.check()?;
        Ok(())
    }

    /// The name names a directory.
    fn check_name(&self) -> Result<()> {
        if self.name.is_empty()
            || self.name.contains('/')
            || self.name.contains('\\')
            || self.name == "."
            || self.name == ".."
        {
            return Err(ExperimentError::Invalid(format!(
                "name '{}' must be a plain directory name",
                crate::check::shorten(&self.name, 80)
            )));
        }
        if self.name.len() > MAX_NAME_BYTES {
            return Err(ExperimentError::Invalid(format!(
                "name '{}' must be at most {MAX_NAME_BYTES} bytes (it names a directory)",
                crate::check::shorten(&self.name, 80)
            )));
        }
        Ok(())
    }

    /// Arms, seeds, step counts, budgets and checkpoints.
    fn check_steps(&self) -> Result<()> {
        if self.algorithms.is_empty() || self.seeds.is_empty() {
            return Err(ExperimentError::Invalid(
                "algorithms and seeds must not be empty".into(),
            ));
        }
        for (key, v) in [
            ("total_steps", self.total_steps),
            ("eval_every", self.eval_every),
            ("checkpoint_every", self.checkpoint_every),
        ] {
            if v == 0 {
                return Err(ExperimentError::Invalid(format!("{key} must be > 0")));
            }
        }
        for a in &self.algorithms {
            let budget = self.total_steps_for(*a);
            if self.eval_every > budget {
                return Err(ExperimentError::Invalid(format!(
                    "eval_every ({}) is more than {}'s budget ({budget} steps): the job would \
                     train to the end with no held-out evaluation and no learning curve",
                    self.eval_every,
                    a.name()
                )));
            }
        }
        if self.checkpoint_every < MIN_CHECKPOINT_EVERY {
            return Err(ExperimentError::Invalid(format!(
                "checkpoint_every must be >= {MIN_CHECKPOINT_EVERY} learner steps, got {}: each \
                 checkpoint writes the networks, optimiser and (SAC) replay buffer, megabytes \
                 each time",
                self.checkpoint_every
            )));
        }
        for (a, v) in &self.budgets {
            if *v == 0 {
                return Err(ExperimentError::Invalid(format!(
                    "budgets.{}: must be > 0",
                    a.name()
                )));
            }
            if !self.algorithms.contains(a) {
                return Err(ExperimentError::Invalid(format!(
                    "budgets.{}: not one of this file's algorithms ({})",
                    a.name(),
                    self.algorithms
                        .iter()
                        .map(|a| a.name())
                        .collect::<Vec<_>>()
                        .join(", ")
                )));
            }
        }
        Ok(())
    }

    /// Threads, envs and parallel jobs.
    fn check_parallelism(&self) -> Result<()> {
        if self.threads_per_job == Some(0) {
            return Err(ExperimentError::Invalid(
                "threads_per_job must be >= 1".into(),
            ));
        }
        if self.num_envs == 0 || self.parallel_jobs == 0 {
            return Err(ExperimentError::Invalid(
                "num_envs and parallel_jobs must be >= 1".into(),
            ));
        }
        if self.num_envs > super::checks::MAX_ENVS {
            return Err(ExperimentError::Invalid(format!(
                "num_envs must be <= {} (about 14 MB each), got {}",
                super::checks::MAX_ENVS,
                self.num_envs
            )));
        }
        Ok(())
    }

    /// No seed or arm listed twice.
    fn check_unique(&self) -> Result<()> {
        let mut seen = std::collections::HashSet::new();
        if let Some(s) = self.seeds.iter().find(|s| !seen.insert(**s)) {
            return Err(ExperimentError::Invalid(format!(
                "seeds: seed {s} is listed twice (one job would run twice at once)"
            )));
        }
        let mut seen = std::collections::HashSet::new();
        if let Some(a) = self.algorithms.iter().find(|a| !seen.insert(**a)) {
            return Err(ExperimentError::Invalid(format!(
                "algorithms: {} is listed twice",
                a.name()
            )));
        }
        Ok(())
    }

    /// The ES and its schedule.
    fn check_es(&self) -> Result<()> {
        super::checks::es(&self.es)?;
        if self.es_schedule.every_steps == 0 {
            return Err(ExperimentError::Invalid(
                "es_schedule.every_steps must be >= 1".into(),
            ));
        }
        if let Some(t) = self.es_schedule.stop_at_success {
            if !(0.0..=1.0).contains(&t) {
                return Err(ExperimentError::Invalid(format!(
                    "es_schedule.stop_at_success must be in [0, 1] (a held-out success rate), got {t}"
                )));
            }
        }
        if self.es_schedule.refit_critic > 0 {
            let off_policy = self
                .algorithms
                .iter()
                .find(|a| a.uses_es() && !a.learner().on_policy);
            if let Some(a) = off_policy {
                return Err(ExperimentError::Invalid(format!(
                    "es_schedule.refit_critic with {}: only an on-policy learner's critic \
                     is refitted after an ES phase",
                    a.name()
                )));
            }
        }
        if !self.es_schedule.apply {
            if let Some(a) = self.algorithms.iter().find(|a| a.reuses_es_experience()) {
                return Err(ExperimentError::Invalid(format!(
                    "es_schedule.apply: false (the placebo) with {}: its ES episodes would be \
                     rolled in a generator PPO never trains with; use a non-reuse arm",
                    a.name()
                )));
            }
        }
        Ok(())
    }

    /// The jobs: algorithm x seed, in file order.
    pub fn jobs(&self) -> Vec<Job> {
        self.algorithms
            .iter()
            .flat_map(|&algorithm| self.seeds.iter().map(move |&seed| Job { algorithm, seed }))
            .collect()
    }

    /// Learner steps of one job of `algorithm`.
    pub fn total_steps_for(&self, algorithm: Algorithm) -> u64 {
        self.budgets
            .get(&algorithm)
            .copied()
            .unwrap_or(self.total_steps)
    }

    pub fn experiment_dir(&self) -> PathBuf {
        self.results.join(&self.name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn learner_sections_are_read_complete_and_written_where_they_stood() {
        let cfg: ExperimentConfig = serde_yaml_ng::from_str(
            "name: t\nalgorithms: [eeppo, sac]\nseeds: [1]\ntotal_steps: 10\neval_every: 5\ncheckpoint_every: 5\nppo: {num_steps: 7}\n",
        )
        .unwrap();
        // The file's value, every other key at its default.
        let ppo: crate::rl::PpoConfig =
            serde_yaml_ng::from_value(cfg.learner_section("ppo").clone()).unwrap();
        assert_eq!(ppo.num_steps, 7);
        assert_eq!(ppo.gamma, crate::rl::PpoConfig::default().gamma);
        assert!(cfg.learner_section("sac").get("buffer_size").is_some());
        // Written back after env, and read again to the same config.
        let text = serde_yaml_ng::to_string(&cfg).unwrap();
        let keys: Vec<&str> = text
            .lines()
            .filter(|l| !l.starts_with(' ') && l.contains(':'))
            .map(|l| l.split(':').next().unwrap())
            .collect();
        let at = |k: &str| keys.iter().position(|x| *x == k).unwrap();
        assert!(
            at("env") < at("ppo") && at("ppo") < at("sac") && at("sac") < at("ftg"),
            "{keys:?}"
        );
        let again: ExperimentConfig = serde_yaml_ng::from_str(&text).unwrap();
        assert_eq!(again, cfg);
    }
}
