//! Soft actor-critic (Haarnoja et al. 2018), as ETG-RL's baseline: a
//! tanh-squashed Gaussian actor, twin Q networks with soft-updated targets,
//! a fixed or automatically tuned temperature, a bounded replay buffer of f32
//! rows, random warm-up steps, and a configurable update-to-data ratio.

mod config;
mod policy;
mod rollout;
mod state;
mod update;

pub use config::{SacConfig, MAX_UPDATES_PER_STEP};
pub use rollout::SacStats;
pub use state::Progress;

use std::path::Path;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::export::PolicyExport;
use super::learner::{mlp_params, read_section, section_as, Learner, Registration};
use super::mlp::{Mlp, ParamSet, Tape};
use super::nn::rand_distr_normal;
use super::optim::Adam;
use super::storage::ReplayBuffer;
use super::vec_env::VecEnvironment;
use super::{kernels, RlError, R};
use policy::{squash, Squashed};

impl Learner for Sac {
    fn kind(&self) -> &'static str {
        "sac"
    }
    fn steps(&self) -> u64 {
        self.progress.global_step
    }
    fn begin(&mut self, env: &mut dyn VecEnvironment, seed: u64) -> R<()> {
        Sac::begin(self, env, seed)
    }
    fn advance(&mut self, env: &mut dyn VecEnvironment) -> R<super::learner::Metrics> {
        if self.policy_only {
            return Err(self.unsupported("training a compact final policy"));
        }
        let stats = self.step(env)?;
        if stats.global_step < self.config.learning_starts {
            return Ok(Vec::new());
        }
        Ok(vec![
            ("sac/critic_loss", stats.critic_loss),
            ("sac/actor_loss", stats.actor_loss),
            ("sac/alpha", stats.alpha),
        ])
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
    fn export(&self) -> R<PolicyExport> {
        Ok(PolicyExport {
            learner: "sac",
            normalizer: None,
            layers: self
                .actor
                .layer_arrays(&self.actor_params.data[self.actor.span()]),
            activation: self.config.activation,
            squash: true,
            action_dim: self.action_dim,
        })
    }
}

/// SAC in the learner registry (`learner::LEARNERS`).
pub const REGISTRATION: Registration = Registration {
    kind: "sac",
    on_policy: false,
    read: |section| read_section::<SacConfig>("sac", section),
    build: |section, shape| {
        let config: SacConfig = section_as("sac", section)?;
        let sac = Sac::new(
            config,
            shape.obs_dim,
            shape.action_dim,
            shape.num_envs,
            shape.seed,
        )?;
        Ok(Box::new(sac))
    },
    memory_bytes: |section, shape| {
        let Ok(c) = section_as::<SacConfig>("sac", section) else {
            return 0;
        };
        let (od, ad) = (shape.obs_dim, shape.action_dim);
        // A full replay buffer (saved and loaded in place,
        // docs/bench/memory.md), and the actor and four critics' weights,
        // gradients and two Adam moments, f32.
        let row = (2 * od + ad + 2) as u64;
        let buffer = 4 * row * c.buffer_size as u64;
        let actor = mlp_params(&c.hidden, od, 2 * ad);
        let critics = 2 * mlp_params(&c.hidden, od + ad, 1);
        buffer + 16 * (actor + 2 * critics)
    },
    memory_key: "sac.buffer_size",
    // The slowest of docs/results/sweep's 6 SAC-family jobs (compute.md):
    // 400 000 learner steps in 125.9 min on one core.
    steps_per_second: 53.0,
    load: |dir, n| Sac::load(dir, n).map(|(l, e)| (Box::new(l) as Box<dyn Learner>, e)),
};

/// Reusable forward tapes of the actor's and the online critics' passes.
#[derive(Default)]
struct Tapes {
    actor: Tape,
    q1: Tape,
    q2: Tape,
}

pub struct Sac {
    pub config: SacConfig,
    pub obs_dim: usize,
    pub action_dim: usize,
    pub num_envs: usize,
    actor_params: ParamSet,
    /// q1 then q2; the targets have the same layout, so `q1` and `q2`
    /// describe both.
    q_params: ParamSet,
    target_params: ParamSet,
    alpha_params: ParamSet,
    actor: Mlp,
    q1: Mlp,
    q2: Mlp,
    actor_opt: Adam,
    q_opt: Adam,
    alpha_opt: Adam,
    actor_grads: Vec<f32>,
    q_grads: Vec<f32>,
    tapes: Tapes,
    pub buffer: ReplayBuffer,
    /// Counters and the stream: what training changes besides the
    /// weights, Adam's moments and the replay buffer, checkpointed whole.
    pub progress: Progress,
    obs: Vec<f32>,
    /// Loaded from a compact final policy (`save_policy`): it acts, and
    /// refuses to train (no critics, no optimiser moments, no buffer).
    pub policy_only: bool,
}

impl Sac {
    pub fn new(
        config: SacConfig,
        obs_dim: usize,
        action_dim: usize,
        num_envs: usize,
        seed: u64,
    ) -> R<Self> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let sizes = |i: usize, o: usize| [vec![i], config.hidden.clone(), vec![o]].concat();
        let (mut ap, mut qp, mut tp, mut alp) = (
            ParamSet::default(),
            ParamSet::default(),
            ParamSet::default(),
            ParamSet::default(),
        );
        let act = config.activation;
        let actor = Mlp::new(
            &mut ap,
            "actor",
            &sizes(obs_dim, 2 * action_dim),
            act,
            0.01,
            &mut rng,
        );
        let q_sizes = sizes(obs_dim + action_dim, 1);
        let mut q_net =
            |p: &mut ParamSet, name: &str| Mlp::new(p, name, &q_sizes, act, 1.0, &mut rng);
        let (q1, q2) = (q_net(&mut qp, "q1"), q_net(&mut qp, "q2"));
        // Targets start as copies of the online critics (drawn and then
        // overwritten, as the reference implementation does: the stream of
        // draws stays the same).
        let _ = (q_net(&mut tp, "q1"), q_net(&mut tp, "q2"));
        tp.data.copy_from_slice(&qp.data);
        alp.add("log_alpha", &[1], vec![config.alpha.ln() as f32]);
        let lr = config.learning_rate;
        Ok(Self {
            actor_opt: Adam::new(&ap, lr, 1e-8),
            q_opt: Adam::new(&qp, lr, 1e-8),
            alpha_opt: Adam::new(&alp, lr, 1e-8),
            actor_grads: vec![0.0; ap.len()],
            q_grads: vec![0.0; qp.len()],
            tapes: Tapes::default(),
            buffer: ReplayBuffer::new(obs_dim, action_dim, config.buffer_size),
            config,
            obs_dim,
            action_dim,
            num_envs,
            actor_params: ap,
            q_params: qp,
            target_params: tp,
            alpha_params: alp,
            actor,
            q1,
            q2,
            progress: Progress {
                global_step: 0,
                updates: 0,
                update_debt: 0.0,
                rng,
            },
            policy_only: false,
            obs: Vec::new(),
        })
    }

    /// The temperature.
    pub fn alpha(&self) -> f64 {
        (self.alpha_params.data[0] as f64).exp()
    }

    /// Samples squashed actions for rows of `obs` (SAC's own stream).
    fn sample_actions(&mut self, obs: &[f32]) -> Squashed {
        let rows = obs.len() / self.obs_dim;
        let out = self.actor.infer(&self.actor_params.data, obs, rows);
        let noise = rand_distr_normal(&mut self.progress.rng, rows * self.action_dim);
        squash(
            &out,
            self.action_dim,
            self.config.log_std_min,
            self.config.log_std_max,
            noise,
        )
    }

    /// The deterministic action tanh(mean) for observations, one row each.
    pub fn act_deterministic(&self, obs: &[f32]) -> R<Vec<f32>> {
        if !obs.len().is_multiple_of(self.obs_dim) {
            return Err(RlError::Shape(format!(
                "SAC: {} observation values are not rows of {}",
                obs.len(),
                self.obs_dim
            )));
        }
        let rows = obs.len() / self.obs_dim;
        let out = self.actor.infer(&self.actor_params.data, obs, rows);
        let ad = self.action_dim;
        Ok((0..rows * ad)
            .map(|k| kernels::tanh_f32(out[(k / ad) * 2 * ad + k % ad]))
            .collect())
    }

    /// The last gradients: (critics q1 then q2, actor), laid out as
    /// `params()`.
    pub fn gradients(&self) -> (&[f32], &[f32]) {
        (&self.q_grads, &self.actor_grads)
    }

    /// The parameter sets: (actor, critics q1 then q2, targets).
    pub fn params(&self) -> (&ParamSet, &ParamSet, &ParamSet) {
        (&self.actor_params, &self.q_params, &self.target_params)
    }

    pub fn param_vector(&self) -> Vec<f32> {
        [
            &self.actor_params,
            &self.q_params,
            &self.target_params,
            &self.alpha_params,
        ]
        .iter()
        .flat_map(|p| p.data.iter().copied())
        .collect()
    }

    /// For tests of the soft update: the online and target critic vectors.
    pub fn critic_vectors(&self) -> (Vec<f32>, Vec<f32>) {
        (self.q_params.data.clone(), self.target_params.data.clone())
    }
}
