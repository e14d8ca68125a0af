//! `gaitlab export`: a finished job's policy as a NumPy archive that runs
//! without gaitlab (python/gaitlab/policy.py is its reference reader): the actor's
//! layers, the observation normaliser, the generator's parameters and the
//! leg geometry its inverse kinematics needs, the standing pose, the
//! residual bound, and a stretch of one episode with gaitlab's own actions
//! and joint targets, so that a reader can check itself.

use std::path::{Path, PathBuf};

use super::npz::Npz;
use crate::env::{EnvLayer, GaitEnv, OBS_DIM};
use crate::experiment::error::{ExperimentError, Result};
use crate::experiment::records::JobState;
use crate::ftg::{Ftg, Oscillator};
use crate::robot::{Quadruped, MOTORS};

/// Control steps of the episode stored for checking (three and a half
/// periods of the default generator).
pub const CHECK_STEPS: usize = 64;

/// The archive's layout version (`meta.json`'s `version`).
pub const FORMAT_VERSION: u32 = 1;

/// What `gaitlab export` writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Everything the policy needs, generator included
    /// (python/gaitlab/policy.py reads it).
    Npz,
    /// The network alone, raw observation to action (`onnx.rs`).
    Onnx,
}

impl Format {
    fn extension(self) -> &'static str {
        match self {
            Format::Npz => "npz",
            Format::Onnx => "onnx",
        }
    }
}

/// Writes the policy of the job at `path` (RUN_DIR/ALG/seedK) to `out`
/// (default JOB/policy.npz or JOB/policy.onnx); returns where.
pub fn export_job(path: &Path, out: Option<&Path>, format: Format) -> Result<PathBuf> {
    let StoredWorld {
        cfg,
        robot,
        learner,
        state,
    } = stored_world(path)?;
    let policy = learner.export()?;
    // A path the user names is written through links as `--out` paths
    // are; the default, in the job's own directory, atomically.
    let write = |bytes: &[u8]| -> Result<PathBuf> {
        let (dest, written) = match out {
            Some(o) => (o.to_path_buf(), crate::io::write_user_path(o, bytes)),
            None => {
                let d = path.join(format!("policy.{}", format.extension()));
                let w = crate::io::write_atomic(&d, bytes);
                (d, w)
            }
        };
        written.map_err(|e| ExperimentError::at(&dest, e))?;
        Ok(dest)
    };
    if format == Format::Onnx {
        return write(&super::onnx::model(&policy, OBS_DIM));
    }
    let mut npz = Npz::default();
    for (i, (w, b)) in policy.layers.iter().enumerate() {
        npz.f32(&format!("actor.{i}.weight"), &w.shape, w.data.clone());
        npz.f32(&format!("actor.{i}.bias"), &b.shape, b.data.clone());
    }
    if let Some(n) = &policy.normalizer {
        npz.f64("obs.mean", &[n.mean.len()], n.mean.clone());
        npz.f64("obs.var", &[n.var.len()], n.var.clone());
    }
    npz.f64("pose", &[MOTORS], robot.default_pose().to_vec());
    if let Some(ftg) = &state.ftg {
        write_ftg(&mut npz, ftg, &robot)?;
    }
    let env = &cfg.env;
    let meta = serde_json::json!({
        "format": "gaitlab-policy",
        "version": FORMAT_VERSION,
        "job": path.display().to_string(),
        "learner": policy.learner,
        "layers": policy.layers.len(),
        "activation": policy.activation,
        "squash": policy.squash,
        "action_dim": policy.action_dim,
        "obs_dim": OBS_DIM,
        "normalize": policy.normalizer.is_some(),
        "obs_clip": policy.normalizer.as_ref().map(|n| n.clip),
        "var_eps": crate::rl::export::VAR_EPS,
        "residual_bound": env.residual_bound,
        // MetaGym's order of additions in the etgrl layer.
        "addition": if env.layer == EnvLayer::Etgrl { "pose+(residual+ftg)" } else { "pose+ftg+residual" },
        "control_dt": env.sim.control_dt(),
        "ftg": state.ftg.is_some(),
        "check_steps": CHECK_STEPS,
        "provenance": crate::provenance::Provenance::current(1),
    });
    npz.bytes(
        "meta.json",
        serde_json::to_vec_pretty(&meta).map_err(ExperimentError::internal)?,
    );
    write_check(&mut npz, &cfg.env, &robot, &state, learner.as_ref())?;
    write(&npz.finish())
}

/// A finished job's world as it trained in it: its experiment, its robot,
/// its final policy and the job state saved with it (its generator:
/// `state.ftg`, the ES's last for an ES arm).
pub struct StoredWorld {
    pub cfg: crate::experiment::ExperimentConfig,
    pub robot: std::sync::Arc<Quadruped>,
    pub learner: Box<dyn crate::rl::Learner>,
    pub state: JobState,
}

/// The world of the job at `path` (RUN_DIR/ALG/seedK), checked as
/// `evaluate` checks it (settings, robot files, manifests).
pub fn stored_world(path: &Path) -> Result<StoredWorld> {
    let (ckpt, cfg) = super::render::job_files(path)?;
    let robot = std::sync::Arc::new(Quadruped::load(&cfg.env.sim)?);
    let (learner, extra) = crate::rl::learner::load(&ckpt, cfg.num_envs)?;
    let state: JobState = serde_json::from_value(extra)
        .map_err(|e| ExperimentError::file("checkpoint", &ckpt, format!("job state: {e}")))?;
    Ok(StoredWorld {
        cfg,
        robot,
        learner,
        state,
    })
}

/// The generator: its fitted weights and bias, its RBF centres, the CPG's
/// parameters, the nominal feet, and each leg's geometry for the IK.
fn write_ftg(npz: &mut Npz, ftg: &Ftg, robot: &Quadruped) -> Result<()> {
    let c = &ftg.config;
    if c.oscillator != Oscillator::Sine {
        return Err(ExperimentError::Invalid(
            "export: the job's generator runs the SO(2) oscillator; the archive's reader \
             (python/gaitlab/policy.py) computes the sine CPG only"
                .into(),
        ));
    }
    let h = c.kernels;
    npz.f64("ftg.weights", &[2, h], ftg.weights.concat());
    npz.f64("ftg.bias", &[2], ftg.bias.to_vec());
    npz.f64("ftg.centres", &[h, 2], c.centres().concat());
    npz.f64(
        "ftg.cpg",
        &[4],
        vec![c.amplitude, c.phase_shift, c.phase_offset, c.period],
    );
    npz.f64("ftg.sigma_sq", &[], vec![c.sigma_sq]);
    npz.f64("ftg.nominal_feet", &[4, 3], c.nominal_feet.concat());
    npz.f64("ftg.com_offset", &[3], c.com_offset.to_vec());
    let legs = &robot.legs;
    npz.f64(
        "legs.hip",
        &[4, 3],
        legs.iter().flat_map(|l| l.hip).collect(),
    );
    npz.f64(
        "legs.thigh_offset",
        &[4],
        legs.iter().map(|l| l.thigh_offset).collect(),
    );
    npz.f64(
        "legs.thigh_length",
        &[4],
        legs.iter().map(|l| l.thigh_length).collect(),
    );
    npz.f64(
        "legs.calf_length",
        &[4],
        legs.iter().map(|l| l.calf_length).collect(),
    );
    Ok(())
}

/// The first `CHECK_STEPS` control steps of an episode from the
/// environment's own start (`GaitEnv::new(.., seed 0, ..)`, then `reset`):
/// each observation, its time, gaitlab's action, the joint targets it gives
/// and the step's reward.
fn write_check(
    npz: &mut Npz,
    env_cfg: &crate::env::EnvConfig,
    robot: &std::sync::Arc<Quadruped>,
    state: &JobState,
    learner: &dyn crate::rl::Learner,
) -> Result<()> {
    let mut env = GaitEnv::new(env_cfg.clone(), robot.clone(), 0, 0)?;
    env.set_generator(
        state
            .ftg
            .clone()
            .map(|f| std::sync::Arc::new(f) as std::sync::Arc<dyn crate::env::TrajectoryGenerator>),
    );
    let mut obs = env.reset()?;
    let (mut o, mut t, mut a, mut q, mut r) = (vec![], vec![], vec![], vec![], vec![]);
    for k in 0..CHECK_STEPS {
        let action = crate::experiment::trainer::act(learner, &obs)?;
        o.extend(obs);
        t.push(k as f64 * env.control_dt());
        a.extend(action);
        q.extend(env.targets(&action));
        let s = env.step(&action)?;
        r.push(s.reward);
        obs = s.obs;
        if s.terminated || s.truncated {
            break;
        }
    }
    let n = t.len();
    npz.f64("check.obs", &[n, OBS_DIM], o);
    npz.f64("check.t", &[n], t);
    npz.f64("check.action", &[n, MOTORS], a);
    npz.f64("check.targets", &[n, MOTORS], q);
    npz.f64("check.reward", &[n], r);
    Ok(())
}
