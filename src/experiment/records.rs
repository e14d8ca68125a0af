//! The typed rows a job keeps as it runs: its evaluations, its training
//! stretches and its ES iterations, and the job state a checkpoint holds
//! besides the learner (they become eval.csv, train.csv, es.csv; the job
//! directory's file names are job_dir.rs's).

use serde::{Deserialize, Serialize};

use super::evaluation::{EvalSummary, HeldOutSummary};
use crate::ftg::es::Es;
use crate::ftg::Ftg;

/// One periodic evaluation: the held-out summary and the nominal episode.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct EvalRow {
    pub learner_steps: u64,
    pub es_steps: u64,
    #[serde(default)]
    pub held_out: HeldOutSummary,
    /// The held-out episodes one by one (eval_episodes.csv).
    #[serde(default)]
    pub episodes: Vec<EvalSummary>,
    /// The nominal start (default when the protocol skips it).
    pub summary: EvalSummary,
}

/// One stretch of training between log points.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct TrainRow {
    pub learner_steps: u64,
    pub es_steps: u64,
    pub episodes: usize,
    pub mean_return: f64,
    pub mean_speed: f64,
    pub falls: usize,
    /// Training episodes per end reason (`EndReason::ALL`).
    #[serde(default)]
    pub ends: std::collections::BTreeMap<String, usize>,
}

/// What a checkpoint holds besides the learner.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct JobState {
    pub boundary: u64,
    pub es_steps: u64,
    /// ES transitions that joined PPO updates (eeppo_reuse).
    #[serde(default)]
    pub es_steps_reused: u64,
    pub next_eval: u64,
    pub next_es: u64,
    pub next_checkpoint: u64,
    pub ftg: Option<Ftg>,
    pub es: Option<Es>,
    pub eval_rows: Vec<EvalRow>,
    pub train_rows: Vec<TrainRow>,
    /// One row per ES iteration (es.csv; jobs before 2026-12-16 have none).
    #[serde(default)]
    pub es_rows: Vec<EsRow>,
    /// The length of the event file (`events::EVENTS`) at this checkpoint:
    /// a resumed job cuts it back to this (jobs before 2026-12-18, and
    /// compact final policies, have 0).
    #[serde(default, skip_serializing_if = "crate::io::is_default")]
    pub events_bytes: u64,
    /// One row per critic refit (`es_schedule.refit_critic`;
    /// critic_refit.csv); none without.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub refit_rows: Vec<RefitRow>,
}

/// One ES iteration as logged: what the candidates scored against the
/// current generator, whether one was adopted, and how far the key points
/// have moved from the prior.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct EsRow {
    pub learner_steps: u64,
    pub iteration: usize,
    pub current: f64,
    pub best_sample: f64,
    pub mean_sample: f64,
    pub adopted: bool,
    pub sigma: f64,
    pub env_steps: usize,
    /// Largest |offset| of a key point from the prior, m.
    pub max_offset: f64,
}

/// One critic refit after an ES phase: its environment steps (not learner
/// steps), and PPO's value loss over its first and its last value-only
/// pass: how far the critic was from the new generator's returns, and how
/// far the refit brought it. Beside them the like-for-like pair that
/// measures the staleness: PPO's value loss over its last update before
/// the phase (old generator) and the refit's over its passes on its first
/// rollout (new generator), the same critic, policy and procedure (records
/// of gaitlab-8a4bb45 have neither).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RefitRow {
    pub learner_steps: u64,
    pub env_steps: u64,
    pub first_value_loss: f64,
    pub last_value_loss: f64,
    #[serde(default)]
    pub ppo_value_loss_before: Option<f64>,
    #[serde(default)]
    pub first_rollout_value_loss: Option<f64>,
}

impl EsRow {
    /// The row of ES iteration `it` at `learner_steps`, the key points then
    /// at offsets `theta` from the prior.
    pub fn of(learner_steps: u64, it: &crate::ftg::es::EsIteration, theta: &[[f64; 2]]) -> Self {
        Self {
            learner_steps,
            iteration: it.iteration,
            current: it.current,
            best_sample: it.best_sample,
            mean_sample: it.mean_sample,
            adopted: it.adopted,
            sigma: it.sigma,
            env_steps: it.env_steps,
            max_offset: theta
                .iter()
                .flat_map(|t| t.iter().map(|v| v.abs()))
                .fold(0.0, f64::max),
        }
    }
}

impl JobState {
    /// What a compact final policy keeps: the FTG and ES state, without
    /// the evaluation and training rows (they are in eval*.csv, train.csv).
    pub fn compact(&self) -> JobState {
        JobState {
            eval_rows: Vec::new(),
            train_rows: Vec::new(),
            es_rows: Vec::new(),
            events_bytes: 0,
            refit_rows: Vec::new(),
            ..self.clone()
        }
    }
}
