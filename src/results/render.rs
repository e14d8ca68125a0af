//! `gaitlab render CHECKPOINT`: the robot walking, as an animated GIF (a
//! three-quarter view following the robot) and side, rear and top
//! snapshots (Fig. 5), drawn in 3-D from the URDF's collision shapes at the
//! link poses of one re-simulated episode (`scene`).

use crate::experiment::error::{ExperimentError, Result};
use crate::plot::PlotError;
use crate::robot::MOTORS;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use plotters::prelude::*;

use super::scene::{self, link_poses, Poses, RobotMesh, View};
use crate::env::{GaitEnv, TrajectoryGenerator, OBS_DIM};
use crate::experiment::config::ExperimentConfig;
use crate::experiment::records::JobState;
use crate::robot::Quadruped;

pub(crate) type BoxedPolicy = Box<dyn Fn(&[f64; OBS_DIM]) -> Result<[f64; MOTORS]> + Send + Sync>;

/// Records the link poses of every control step of one episode: from the
/// environment's first start (as `final_trajectory.csv`), or from `start`.
fn record(
    env_cfg: &crate::env::EnvConfig,
    a1: &Arc<Quadruped>,
    ftg: Option<Arc<dyn TrajectoryGenerator>>,
    policy: crate::experiment::evaluation::EvalPolicy,
    start: Option<&crate::env::Start>,
) -> Result<Vec<Poses>> {
    let mut env = GaitEnv::new(env_cfg.clone(), a1.clone(), 0, 0)?;
    env.set_generator(ftg);
    let mut obs = match start {
        Some(s) => env.reset_from(s),
        None => env.reset(),
    }?;
    let mut frames = Vec::new();
    for _ in 0..env_cfg.episode_steps {
        let s = env.step(&policy(&obs)?)?;
        obs = s.obs;
        frames.push(link_poses(&a1.model, env.sim().world(), env.sim().robot())?);
        if s.terminated || s.truncated {
            break;
        }
    }
    Ok(frames)
}

/// Where the camera looks: the base, at a fixed height (no bobbing).
fn follow(poses: &Poses) -> nalgebra::Point3<f64> {
    let b = poses[0].translation.vector;
    nalgebra::Point3::new(b.x, b.y, 0.2)
}

/// The base's heading (yaw of its x axis), averaged over the frames
/// within `half` steps of `k` so that the camera does not sway with the gait.
fn heading(frames: &[Poses], k: usize, half: usize) -> f64 {
    let (lo, hi) = (k.saturating_sub(half), (k + half + 1).min(frames.len()));
    let (mut c, mut s) = (0.0, 0.0);
    for poses in &frames[lo..hi] {
        let x = poses[0].rotation * nalgebra::Vector3::x();
        let yaw = x.y.atan2(x.x);
        c += yaw.cos();
        s += yaw.sin();
    }
    s.atan2(c)
}

/// A stored policy (a checkpoint or a compact final policy, of whichever
/// learner wrote it) as a deterministic policy, and the job state saved
/// with it.
pub fn load_policy(ckpt: &Path, num_envs: usize) -> Result<(BoxedPolicy, serde_json::Value)> {
    let (learner, extra) = crate::rl::learner::load(ckpt, num_envs)?;
    let policy: BoxedPolicy = Box::new(move |o: &[f64; OBS_DIM]| {
        Ok(crate::experiment::trainer::act(learner.as_ref(), o)?)
    });
    Ok((policy, extra))
}

/// The experiment file and final checkpoint of a job directory (or of a
/// checkpoint in one: `final_policy`, or an unfinished job's `checkpoint`).
pub(crate) fn job_files(path: &Path) -> Result<(PathBuf, ExperimentConfig)> {
    if !path.is_dir() {
        return Err(ExperimentError::Invalid(format!(
            "{}: not a job directory (RUN_DIR/ALG/seedK) or checkpoint",
            path.display()
        )));
    }
    let is_checkpoint = |p: &Path| p.join(crate::rl::checkpoint::STATE).is_file();
    let ckpt = if path.join(crate::experiment::job_dir::POLICY).is_dir() {
        path.join(crate::experiment::job_dir::POLICY)
    } else if path.join(crate::experiment::job_dir::FINAL).exists() {
        return Err(ExperimentError::Invalid(format!(
            "{}: the job has no final_policy",
            path.display()
        )));
    } else if path.join(crate::experiment::job_dir::CHECKPOINT).is_dir() {
        return Err(ExperimentError::Invalid(format!(
            "{}: the job has not finished (no final_policy); to act with its latest training \
             checkpoint, give {}",
            path.display(),
            path.join(crate::experiment::job_dir::CHECKPOINT).display()
        )));
    } else if is_checkpoint(path) {
        path.to_path_buf()
    } else {
        return Err(ExperimentError::Invalid(format!(
            "{}: not a job directory (RUN_DIR/ALG/seedK: no final_policy or checkpoint in it) \
             or a checkpoint (no state.json)",
            path.display()
        )));
    };
    let job_dir = crate::io::parent_of(&ckpt).to_path_buf();
    let run_dir = job_dir
        .parent()
        .and_then(Path::parent)
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let exp_file = run_dir.join(crate::experiment::job_dir::EXPERIMENT_FILE);
    let text = crate::io::read_yaml(&exp_file, "experiment file").map_err(|e| {
        ExperimentError::Invalid(format!(
            "{e} (this takes a job directory of an experiment, RUN_DIR/ALG/seedK)"
        ))
    })?;
    let cfg: ExperimentConfig = serde_yaml_ng::from_str(&text)
        .map_err(|e| ExperimentError::file("experiment file", &exp_file, e))?;
    check_stored(&job_dir, &ckpt, &cfg)?;
    Ok((ckpt, cfg))
}

/// Whether a finished job may be acted with under `cfg`: its policy is of
/// its arm's learner, and, where the job recorded them, the settings that
/// decide its numbers and the robot files it ran with are the ones
/// `cfg` gives now.
fn check_stored(job_dir: &Path, ckpt: &Path, cfg: &ExperimentConfig) -> Result<()> {
    let (_, job) = crate::experiment::job_dir::JobDir::parse(job_dir)?;
    let algorithm = job.algorithm;
    let learner = crate::rl::checkpoint::learner_of(ckpt)?;
    if learner != algorithm.learner().kind {
        return Err(ExperimentError::Invalid(format!(
            "{}: a {learner} policy, but the job is {} (a {} arm); the job directory holds \
             another job's policy",
            ckpt.display(),
            job.id(),
            algorithm.learner().kind
        )));
    }
    if let Some(stored) = crate::experiment::guard::stored_config(job_dir)? {
        let changed = crate::experiment::guard::relevant_changes(
            &stored,
            &crate::experiment::guard::effective_config(cfg, job)?,
            job,
        );
        if !changed.is_empty() {
            return Err(ExperimentError::Invalid(format!(
                "{}: the job ran with other settings or robot files than its experiment.yaml \
                 and the robot's files give now ({}); restore them to act with its policy",
                job_dir.display(),
                changed.join("; ")
            )));
        }
    }
    Ok(())
}

/// A finished job as stored: its experiment, final checkpoint, robot,
/// policy and FTG.
pub(crate) struct StoredJob {
    pub ckpt: PathBuf,
    pub cfg: ExperimentConfig,
    pub a1: Arc<Quadruped>,
    pub policy: BoxedPolicy,
    pub ftg: Option<Arc<dyn TrajectoryGenerator>>,
}

impl StoredJob {
    pub fn load(path: &Path) -> Result<Self> {
        let (ckpt, cfg) = job_files(path)?;
        let a1 = Arc::new(Quadruped::load(&cfg.env.sim)?);
        let (policy, extra) = load_policy(&ckpt, cfg.num_envs)?;
        let state: JobState = serde_json::from_value(extra)
            .map_err(|e| ExperimentError::file("checkpoint", &ckpt, format!("job state: {e}")))?;
        let ftg = state
            .ftg
            .map(|f| Arc::new(f) as Arc<dyn TrajectoryGenerator>);
        Ok(Self {
            ckpt,
            cfg,
            a1,
            policy,
            ftg,
        })
    }

    /// The job directory (the checkpoint's parent).
    fn dir(&self) -> PathBuf {
        self.ckpt.parent().unwrap_or(Path::new(".")).to_path_buf()
    }
}

/// `gaitlab evaluate`: the final policy of a job on `starts` held-out starts
/// of stream `seed`; writes episodes.csv and summary.json, returns the
/// summary as one JSON line.
pub fn evaluate_job(
    path: &Path,
    starts: Option<usize>,
    seed: Option<u64>,
    out: Option<&Path>,
) -> Result<String> {
    use crate::experiment::evaluation::{episodes_csv, evaluate_protocol};
    let job = StoredJob::load(path)?;
    let mut protocol = job.cfg.evaluation.clone();
    protocol.episodes = starts.unwrap_or(protocol.episodes);
    protocol.seed = seed.unwrap_or(protocol.seed);
    protocol.nominal = false;
    if protocol.episodes == 0 {
        return Err(ExperimentError::Invalid("--starts must be >= 1".into()));
    }
    let e = evaluate_protocol(
        &protocol,
        &job.cfg.env,
        &job.a1,
        job.ftg.clone(),
        job.policy.as_ref(),
        crate::experiment::runner::available_cores(),
    )?;
    let out_dir = out.map(Path::to_path_buf).unwrap_or_else(|| {
        job.dir().join(format!(
            "evaluate_seed{}_n{}",
            protocol.seed, protocol.episodes
        ))
    });
    crate::io::create_dir(&out_dir).map_err(|e| ExperimentError::at(&out_dir, e))?;
    crate::io::write_atomic(
        &out_dir.join("episodes.csv"),
        episodes_csv(&e.episodes, protocol.min_speed).as_bytes(),
    )
    .map_err(|e| ExperimentError::at(&out_dir.join("episodes.csv"), e))?;
    let line = serde_json::to_string(&e.summary).map_err(ExperimentError::internal)?;
    crate::io::write_atomic(
        &out_dir.join("summary.json"),
        format!("{line}\n").as_bytes(),
    )
    .map_err(|e| ExperimentError::at(&out_dir.join("summary.json"), e))?;
    Ok(line)
}

/// What a render shows, written beside it (`render.json`), so that a page
/// that captions a render can check that it is the captioned job's.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RenderStamp {
    /// The arm (the job directory's parent's name) and the seed.
    pub algorithm: String,
    pub seed: u64,
    /// FNV-1a 64 of the policy's weights, hex: which policy was drawn.
    pub policy: String,
}

/// The file a render's stamp is written to.
pub const RENDER_STAMP: &str = "render.json";

impl RenderStamp {
    /// The stamp of the job at `job_dir` (RUN_DIR/ALG/seedK) as it stands.
    pub fn of_job(job_dir: &Path, ckpt: &Path) -> Result<Self> {
        let name = |p: Option<&Path>| {
            p.and_then(|p| p.file_name())
                .map(|n| n.to_string_lossy().to_string())
                .unwrap_or_default()
        };
        let seed_dir = name(Some(job_dir));
        let seed = seed_dir
            .strip_prefix("seed")
            .and_then(|s| s.parse().ok())
            .ok_or_else(|| {
                ExperimentError::Invalid(format!(
                    "{}: not a job directory (RUN_DIR/ALG/seedK)",
                    job_dir.display()
                ))
            })?;
        let weights = ckpt.join("weights.safetensors");
        let bytes = std::fs::read(&weights).map_err(|e| ExperimentError::at(&weights, e))?;
        let mut hash = crate::rl::checkpoint::Fnv1a64::default();
        hash.update(&bytes);
        Ok(Self {
            algorithm: name(job_dir.parent()),
            seed,
            policy: hash.hex(),
        })
    }

    /// The stamp of the render in `render_dir`, if it has one.
    pub fn of_render(render_dir: &Path) -> Option<Self> {
        let text = std::fs::read_to_string(render_dir.join(RENDER_STAMP)).ok()?;
        serde_json::from_str(&text).ok()
    }

    /// How frames name what they show.
    pub fn label(&self) -> String {
        format!("{} seed {}", self.algorithm, self.seed)
    }
}

/// Loads the policy, FTG and environment of a job and renders it; every
/// frame and snapshot names the arm, the seed and the time, and
/// `render.json` records which job and policy were drawn.
pub fn render(path: &Path, out: Option<&Path>) -> Result<Vec<PathBuf>> {
    render_with(path, out, false)
}

/// `render`, and with `mp4` the episode as `walk.mp4` too
/// (`gaitlab render --mp4`; `video.rs`).
pub fn render_with(path: &Path, out: Option<&Path>, mp4: bool) -> Result<Vec<PathBuf>> {
    crate::plot::register_fonts();
    let job = StoredJob::load(path)?;
    let job_dir = job.dir();
    let stamp = RenderStamp::of_job(&job_dir, &job.ckpt)?;
    let frames = record(
        &job.cfg.env,
        &job.a1,
        job.ftg.clone(),
        job.policy.as_ref(),
        None,
    )?;
    let out_dir = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| job_dir.join("render"));
    crate::io::create_dir(&out_dir).map_err(|e| ExperimentError::at(&out_dir, e))?;
    let mesh = RobotMesh::new(&job.a1.model);
    let scale = camera_scale(&job.a1);
    let dt = job.cfg.env.sim.control_dt();
    let look = Look {
        mesh: &mesh,
        scale,
        dt,
        label: stamp.label(),
    };
    let gif = write_gif(&out_dir, &frames, &look)?;
    let snap = write_snapshots(&out_dir, &frames, &look)?;
    let stamp_path = out_dir.join(RENDER_STAMP);
    let json = serde_json::to_string_pretty(&stamp).map_err(ExperimentError::internal)?;
    crate::io::write_atomic(&stamp_path, json.as_bytes())
        .map_err(|e| ExperimentError::at(&stamp_path, e))?;
    let mut written = vec![gif, snap];
    if mp4 {
        // The evaluation's first held-out start, which no training or
        // selection saw.
        let protocol = &job.cfg.evaluation;
        let start =
            crate::experiment::evaluation::held_out_starts(&protocol.start, 1, protocol.seed)[0];
        let frames = record(
            &job.cfg.env,
            &job.a1,
            job.ftg.clone(),
            job.policy.as_ref(),
            Some(&start),
        )?;
        let camera_at = |k: usize| (follow(&frames[k]), heading(&frames, k, 20));
        let episode = super::video::Episode {
            frames: &frames,
            mesh: &mesh,
            scale,
            dt,
            label: format!("{}, held-out start 1", stamp.label()),
            camera_at: &camera_at,
        };
        written.push(super::video::write_mp4(
            &out_dir.join("walk.mp4"),
            &episode,
        )?);
    }
    Ok(written)
}

/// What every frame of a render shares: the robot's mesh, the cameras'
/// distance, the control step and the caption's label.
struct Look<'a> {
    mesh: &'a RobotMesh,
    scale: f64,
    dt: f64,
    label: String,
}

/// walk.gif: every third control step, in real time (about 13 frames/s),
/// from three quarters behind, following the robot.
fn write_gif(out_dir: &Path, frames: &[Poses], look: &Look) -> Result<PathBuf> {
    let gif = out_dir.join("walk.gif");
    let io_err = |p: &Path, e: std::io::Error| ExperimentError::at(p, e);
    let tmp = crate::io::temporary_keeping_extension(&gif).map_err(|e| io_err(&gif, e))?;
    {
        let (w, h) = (360, 240);
        let stride = 3;
        let delay_ms = (stride as f64 * look.dt * 1000.0).round() as u32;
        let root = BitMapBackend::gif(&tmp, (w, h), delay_ms)
            .map_err(|e| PlotError(e.to_string()))?
            .into_drawing_area();
        for (k, poses) in frames.iter().enumerate().step_by(stride) {
            let camera =
                View::ThreeQuarter.camera(follow(poses), heading(frames, k, 20), h, look.scale);
            let title = format!(
                "{}, t = {:.2} s, x = {:.2} m",
                look.label,
                (k + 1) as f64 * look.dt,
                poses[0].translation.x
            );
            scene::draw(&root, look.mesh, poses, &camera, &title)?;
            root.present().map_err(|e| PlotError(e.to_string()))?;
        }
    }
    crate::io::commit_temporary(&tmp, &gif).map_err(|e| io_err(&gif, e))?;
    Ok(gif)
}

/// snapshots.png: the middle frame from the side, the rear and the top.
fn write_snapshots(out_dir: &Path, frames: &[Poses], look: &Look) -> Result<PathBuf> {
    let io_err = |p: &Path, e: std::io::Error| ExperimentError::at(p, e);
    let snap = out_dir.join("snapshots.png");
    let snap_tmp = crate::io::temporary_keeping_extension(&snap).map_err(|e| io_err(&snap, e))?;
    {
        let (w, h) = (1200, 360);
        let root = BitMapBackend::new(&snap_tmp, (w, h)).into_drawing_area();
        let areas = root.split_evenly((1, 3));
        let k = frames.len() / 2;
        let poses = &frames[k];
        for (area, view) in areas.iter().zip([View::Side, View::Rear, View::Top]) {
            let camera = view.camera(follow(poses), heading(frames, k, 0), h, look.scale);
            let title = format!(
                "{}: {}, t = {:.2} s",
                look.label,
                view.label(),
                (k + 1) as f64 * look.dt
            );
            scene::draw(area, look.mesh, poses, &camera, &title)?;
        }
        root.present().map_err(|e| PlotError(e.to_string()))?;
    }
    crate::io::commit_temporary(&snap_tmp, &snap).map_err(|e| io_err(&snap, e))?;
    Ok(snap)
}

/// How far the cameras stand back: the robot's hip span plus leg length
/// over the A1's (exactly 1 for the A1, whose framing the views were made
/// for).
fn camera_scale(robot: &Quadruped) -> f64 {
    let size = |hip_x: f64, thigh: f64, calf: f64| 2.0 * hip_x + (thigh + calf);
    let leg = &robot.legs[0];
    size(leg.hip[0].abs(), leg.thigh_length, leg.calf_length) / size(0.183, 0.2, 0.2)
}
