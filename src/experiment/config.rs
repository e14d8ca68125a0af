//! Experiment files: which algorithms, seeds and budgets, and every learner,
//! environment and FTG setting. Unknown keys are errors naming the key and
//! the file.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::evaluation::EvaluationConfig;
use crate::env::EnvConfig;
use crate::ftg::es::EsConfig;
use crate::ftg::FtgConfig;
use crate::rl::{PpoConfig, SacConfig};

/// The algorithms, as named in experiment files.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Algorithm {
    /// The paper's EEPPO: FTG + ES phases + residual PPO.
    Eeppo,
    /// EEPPO whose ES "experience" reaches PPO: the ES rolls its candidates
    /// with the current stochastic policy, and the winner's episode (in the
    /// FTG PPO continues with) joins the next PPO update as on-policy data.
    EeppoReuse,
    /// The paper's baseline: SAC without the FTG.
    Sac,
    /// Ablation: PPO without the FTG.
    Ppo,
    /// Ablation: PPO with the default FTG, no ES.
    PpoFixedFtg,
    /// ETG-RL: SAC with the FTG and ES.
    SacEtg,
}

impl Algorithm {
    pub fn name(&self) -> &'static str {
        match self {
            Algorithm::Eeppo => "eeppo",
            Algorithm::EeppoReuse => "eeppo_reuse",
            Algorithm::Sac => "sac",
            Algorithm::Ppo => "ppo",
            Algorithm::PpoFixedFtg => "ppo_fixed_ftg",
            Algorithm::SacEtg => "sac_etg",
        }
    }
    pub fn uses_ftg(&self) -> bool {
        matches!(
            self,
            Algorithm::Eeppo | Algorithm::EeppoReuse | Algorithm::PpoFixedFtg | Algorithm::SacEtg
        )
    }
    pub fn uses_es(&self) -> bool {
        matches!(
            self,
            Algorithm::Eeppo | Algorithm::EeppoReuse | Algorithm::SacEtg
        )
    }
    /// The ES's episodes feed the learner (eeppo_reuse).
    pub fn reuses_es_experience(&self) -> bool {
        matches!(self, Algorithm::EeppoReuse)
    }
    pub fn is_sac(&self) -> bool {
        matches!(self, Algorithm::Sac | Algorithm::SacEtg)
    }
}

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
}

impl Default for EsSchedule {
    fn default() -> Self {
        Self {
            every_steps: 50_000,
            iterations: 10,
            start_steps: 0,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentConfig {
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
    /// Checkpoint every this many learner steps.
    pub checkpoint_every: u64,
    #[serde(default)]
    pub env: EnvConfig,
    #[serde(default)]
    pub ppo: PpoConfig,
    #[serde(default)]
    pub sac: SacConfig,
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
fn refuse_learner_budgets(text: &str) -> Result<(), String> {
    let value: serde_yaml_ng::Value = serde_yaml_ng::from_str(text).map_err(|e| e.to_string())?;
    for learner in ["ppo", "sac"] {
        if value
            .get(learner)
            .and_then(|l| l.get("total_steps"))
            .is_some()
        {
            return Err(format!(
                "{learner}.total_steps: a job's budget is the file's total_steps, or \
                 budgets: {{ALGORITHM: STEPS}} for one algorithm (PPO's learning-rate decay follows it); \
                 remove {learner}.total_steps"
            ));
        }
    }
    Ok(())
}

impl ExperimentConfig {
    pub fn from_file(path: &Path) -> Result<Self, String> {
        let text = crate::io::read_yaml(path, "experiment file")?;
        refuse_learner_budgets(&text)
            .map_err(|e| format!("experiment file {}: {e}", path.display()))?;
        let mut cfg: Self = serde_yaml_ng::from_str(&text)
            .map_err(|e| format!("experiment file {}: {e}", path.display()))?;
        cfg.fill_from_robot(&text)
            .map_err(|e| format!("experiment file {}: {e}", path.display()))?;
        cfg.validate()
            .map_err(|e| format!("experiment file {}: {e}", path.display()))?;
        Ok(cfg)
    }

    /// What the file leaves out of the FTG's robot geometry comes from the
    /// robot it simulates: `ftg.nominal_feet` from the spec, `ftg.com_offset`
    /// from the URDF (the base link's inertial origin).
    fn fill_from_robot(&mut self, text: &str) -> Result<(), String> {
        let value: serde_yaml_ng::Value =
            serde_yaml_ng::from_str(text).map_err(|e| e.to_string())?;
        let given = |key: &str| value.get("ftg").and_then(|f| f.get(key)).is_some();
        let (feet, com) = (given("nominal_feet"), given("com_offset"));
        if feet && com {
            return Ok(());
        }
        let robot = crate::robot::Quadruped::load(&self.env.sim).map_err(|e| e.to_string())?;
        if !feet {
            self.ftg.nominal_feet = robot.spec.nominal_feet;
        }
        if !com {
            self.ftg.com_offset = robot.com_offset;
        }
        Ok(())
    }

    pub fn validate(&self) -> Result<(), String> {
        if self.name.is_empty()
            || self.name.contains('/')
            || self.name.contains('\\')
            || self.name == "."
            || self.name == ".."
        {
            return Err(format!(
                "name '{}' must be a plain directory name",
                self.name
            ));
        }
        if self.algorithms.is_empty() || self.seeds.is_empty() {
            return Err("algorithms and seeds must not be empty".into());
        }
        for (key, v) in [
            ("total_steps", self.total_steps),
            ("eval_every", self.eval_every),
            ("checkpoint_every", self.checkpoint_every),
        ] {
            if v == 0 {
                return Err(format!("{key} must be > 0"));
            }
        }
        for (a, v) in &self.budgets {
            if *v == 0 {
                return Err(format!("budgets.{}: must be > 0", a.name()));
            }
            if !self.algorithms.contains(a) {
                return Err(format!(
                    "budgets.{}: not one of this file's algorithms ({})",
                    a.name(),
                    self.algorithms
                        .iter()
                        .map(|a| a.name())
                        .collect::<Vec<_>>()
                        .join(", ")
                ));
            }
        }
        if self.threads_per_job == Some(0) {
            return Err("threads_per_job must be >= 1".into());
        }
        if self.num_envs == 0 || self.parallel_jobs == 0 {
            return Err("num_envs and parallel_jobs must be >= 1".into());
        }
        if self.num_envs > super::checks::MAX_ENVS {
            return Err(format!(
                "num_envs must be <= {} (about 14 MB each), got {}",
                super::checks::MAX_ENVS,
                self.num_envs
            ));
        }
        let mut seen = std::collections::HashSet::new();
        if let Some(s) = self.seeds.iter().find(|s| !seen.insert(**s)) {
            return Err(format!(
                "seeds: seed {s} is listed twice (one job would run twice at once)"
            ));
        }
        let mut seen = std::collections::HashSet::new();
        if let Some(a) = self.algorithms.iter().find(|a| !seen.insert(**a)) {
            return Err(format!("algorithms: {} is listed twice", a.name()));
        }
        super::checks::ppo(&self.ppo)?;
        super::checks::sac(&self.sac)?;
        super::checks::es(&self.es)?;
        if self.es_schedule.every_steps == 0 {
            return Err("es_schedule.every_steps must be >= 1".into());
        }
        self.env.validate().map_err(|e| format!("env: {e}"))?;
        self.ftg.validate().map_err(|e| format!("ftg: {e}"))?;
        self.evaluation.validate()?;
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

/// One algorithm on one seed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Job {
    pub algorithm: Algorithm,
    pub seed: u64,
}

impl Job {
    pub fn id(&self) -> String {
        format!("{}/seed{}", self.algorithm.name(), self.seed)
    }

    pub fn dir(&self, experiment_dir: &Path) -> PathBuf {
        experiment_dir
            .join(self.algorithm.name())
            .join(format!("seed{}", self.seed))
    }
}
