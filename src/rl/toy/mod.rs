//! The smallest learner there is, compiled into the unit tests only: it
//! acts with zeros (with a generator, the generator alone) and learns
//! nothing. It shows what a new learner is, and its test that a learner
//! added to `learners!` gets its arms through a run and into every table,
//! each arm its own row. A real learner starts from a copy of `sac/`.

use crate::check::ConfigError;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::checkpoint;
use super::learner::{read_section, section_as, Hyperparameters, Learner, Metrics, Registration};
use super::tensors::{Array, Tensors};
use super::vec_env::{check_sizes, VecEnvironment};
use super::R;

/// The toy's section (`toy:`); it has no keys.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ToyConfig {}

impl Hyperparameters for ToyConfig {
    fn check(&self) -> Result<(), ConfigError> {
        Ok(())
    }
}

/// Everything a toy checkpoint holds besides its one (zero) tensor.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct ToyState {
    obs_dim: usize,
    action_dim: usize,
    num_envs: usize,
    global_step: u64,
}

pub struct Toy {
    state: ToyState,
}

impl Toy {
    fn save_as(&self, dir: &Path, extra: serde_json::Value, policy_only: bool) -> R<()> {
        let ad = self.state.action_dim;
        let tensors = Tensors::from([("action".to_string(), Array::new(&[ad], &vec![0.0; ad]))]);
        let mut json = serde_json::to_value(&self.state)
            .map_err(|e| super::RlError::checkpoint(dir, e))?;
        json["extra"] = extra;
        json[checkpoint::LEARNER_KEY] = "toy".into();
        json[checkpoint::POLICY_ONLY_KEY] = policy_only.into();
        checkpoint::save(dir, &tensors, &json)
    }

    fn load(dir: &Path, num_envs: usize) -> R<(Self, serde_json::Value)> {
        let (_, json) = checkpoint::load(dir)?;
        let state: ToyState = checkpoint::parse_state(dir, &json)?;
        checkpoint::check_num_envs(dir, state.num_envs, num_envs)?;
        let extra = json.get("extra").cloned().unwrap_or_default();
        Ok((Self { state }, extra))
    }
}

impl Learner for Toy {
    fn kind(&self) -> &'static str {
        "toy"
    }
    fn steps(&self) -> u64 {
        self.state.global_step
    }
    fn begin(&mut self, env: &mut dyn VecEnvironment, seed: u64) -> R<()> {
        let s = &self.state;
        check_sizes(env, "toy", s.num_envs, s.obs_dim, s.action_dim)?;
        env.reset(seed)?;
        Ok(())
    }
    fn advance(&mut self, env: &mut dyn VecEnvironment) -> R<Metrics> {
        let s = &mut self.state;
        env.step(&vec![0.0; s.num_envs * s.action_dim])?;
        s.global_step += s.num_envs as u64;
        Ok(Vec::new())
    }
    fn act(&self, obs: &[f32]) -> R<Vec<f32>> {
        let rows = obs.len() / self.state.obs_dim.max(1);
        Ok(vec![0.0; rows * self.state.action_dim])
    }
    fn save(&self, dir: &Path, extra: serde_json::Value) -> R<()> {
        self.save_as(dir, extra, false)
    }
    fn save_policy(&self, dir: &Path, extra: serde_json::Value) -> R<()> {
        self.save_as(dir, extra, true)
    }
}

/// The toy in the learner registry (unit tests only).
pub const REGISTRATION: Registration = Registration {
    kind: "toy",
    on_policy: false,
    read: |section| read_section::<ToyConfig>("toy", section),
    build: |section, shape| {
        let _: ToyConfig = section_as("toy", section)?;
        Ok(Box::new(Toy {
            state: ToyState {
                obs_dim: shape.obs_dim,
                action_dim: shape.action_dim,
                num_envs: shape.num_envs,
                global_step: 0,
            },
        }))
    },
    memory_bytes: |_, _| 0,
    memory_key: "",
    steps_per_second: 10_000.0,
    load: |dir, n| Toy::load(dir, n).map(|(l, e)| (Box::new(l) as Box<dyn Learner>, e)),
};

#[cfg(test)]
mod tests {
    use crate::experiment::runner::{run_jobs, RunOptions};
    use crate::experiment::ExperimentConfig;

    #[test]
    fn a_new_learners_arms_run_and_keep_their_own_rows_in_every_table() {
        // The toy's three arms (alone, on the fixed FTG, with the ES) beside
        // PPO's: each job runs, and each table that lists arms lists each
        // of the four once, PPO's first (the paper's arms lead), then the
        // toy's in the registry's order.
        let d = std::env::temp_dir().join(format!("gaitlab-toy-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        let file = d.join("toy.yaml");
        std::fs::write(
            &file,
            format!(
                "name: toy\nresults: {}\nalgorithms: [toy_etg, toy, ppo, toy_fixed_ftg]\n\
                 seeds: [0]\ntotal_steps: 256\nnum_envs: 2\nparallel_jobs: 1\n\
                 eval_every: 256\ncheckpoint_every: 256\nenv:\n  episode_steps: 40\n\
                 ppo:\n  hidden: [8]\n  num_steps: 64\n  minibatch_size: 64\n  update_epochs: 1\n\
                 es:\n  population: 2\n  episode_steps: 10\n\
                 es_schedule:\n  every_steps: 256\n  iterations: 1\n\
                 evaluation:\n  episodes: 2\n",
                d.join("results").display()
            ),
        )
        .unwrap();
        let cfg = ExperimentConfig::from_file(&file).unwrap();
        let options = RunOptions {
            threads: Some(1),
            restart: false,
        };
        run_jobs(&cfg, &cfg.jobs(), &options).unwrap();
        let run = cfg.experiment_dir();
        crate::results::tables::write_all(&run).unwrap();
        let want = ["ppo", "toy", "toy_fixed_ftg", "toy_etg"];
        for table in ["heldout.csv", "comparison.csv", "compute.csv"] {
            let text = std::fs::read_to_string(run.join("tables").join(table)).unwrap();
            let arms: Vec<&str> = text
                .lines()
                .skip(1)
                .map(|l| l.split(',').next().unwrap())
                .collect();
            assert_eq!(arms, want, "{table}:\n{text}");
        }
        let _ = std::fs::remove_dir_all(&d);
    }
}
