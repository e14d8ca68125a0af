//! `gaitlab render CHECKPOINT`: the robot walking, as an animated GIF (side
//! view, following the robot) and side, rear and left snapshots (Fig. 5),
//! drawn as stick figures from the simulated link positions.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::config::ExperimentConfig;
use super::trainer::JobState;
use crate::env::{GaitEnv, TrajectoryGenerator, OBS_DIM};
use crate::robot::A1;

/// Legs as chains of link names, hip to toe.
const LEGS: [[&str; 4]; 4] = [
    ["FR_hip", "FR_upper", "FR_lower", "FR_toe"],
    ["FL_hip", "FL_upper", "FL_lower", "FL_toe"],
    ["RR_hip", "RR_upper", "RR_lower", "RR_toe"],
    ["RL_hip", "RL_upper", "RL_lower", "RL_toe"],
];

type Frame = Vec<Vec<[f64; 3]>>; // trunk outline, then the four legs
pub(crate) type BoxedPolicy =
    Box<dyn Fn(&[f64; OBS_DIM]) -> Result<[f64; 12], String> + Send + Sync>;

/// Records the stick figure of every control step of one episode.
fn record(
    env_cfg: &crate::env::EnvConfig,
    a1: &Arc<A1>,
    ftg: Option<Arc<dyn TrajectoryGenerator>>,
    policy: super::evaluation::EvalPolicy,
) -> Result<Vec<Frame>, String> {
    let mut env = GaitEnv::new(env_cfg.clone(), a1.clone(), 0, 0).map_err(|e| e.to_string())?;
    env.set_generator(ftg);
    let mut obs = env.reset().map_err(|e| e.to_string())?;
    let index = |name: &str| a1.model.link_index(name).map_err(|e| e.to_string());
    let legs: Vec<Vec<usize>> = LEGS
        .iter()
        .map(|l| l.iter().map(|n| index(n)).collect::<Result<Vec<_>, _>>())
        .collect::<Result<_, _>>()?;
    let mut frames = Vec::new();
    for _ in 0..env_cfg.episode_steps {
        let s = env.step(&policy(&obs)?).map_err(|e| e.to_string())?;
        obs = s.obs;
        let links = env
            .sim()
            .world()
            .link_states(env.sim().robot())
            .map_err(|e| e.to_string())?;
        let pos = |k: usize| links[k - 1].position;
        let hips = [
            pos(legs[0][0]),
            pos(legs[1][0]),
            pos(legs[3][0]),
            pos(legs[2][0]),
            pos(legs[0][0]),
        ];
        let mut frame = vec![hips.to_vec()];
        for leg in &legs {
            frame.push(leg.iter().map(|&k| pos(k)).collect());
        }
        frames.push(frame);
        if s.terminated || s.truncated {
            break;
        }
    }
    Ok(frames)
}

/// Draws one frame projected on two axes, centred on `centre`.
fn draw<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    frame: &Frame,
    axes: (usize, usize),
    mirror: bool,
    centre: f64,
    title: &str,
) -> Result<(), String> {
    let e = |x: String| x;
    area.fill(&WHITE).map_err(|x| e(x.to_string()))?;
    let h = 0.45;
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 16))
        .margin(6)
        .x_label_area_size(24)
        .y_label_area_size(36)
        .build_cartesian_2d((centre - h)..(centre + h), -0.05..0.45)
        .map_err(|x| e(x.to_string()))?;
    chart
        .configure_mesh()
        .label_style(("sans-serif", 10))
        .draw()
        .map_err(|x| e(x.to_string()))?;
    chart
        .draw_series(std::iter::once(PathElement::new(
            vec![(centre - h, 0.0), (centre + h, 0.0)],
            BLACK.stroke_width(2),
        )))
        .map_err(|x| e(x.to_string()))?;
    let proj = |p: &[f64; 3]| {
        let u = p[axes.0];
        (if mirror { 2.0 * centre - u } else { u }, p[axes.1])
    };
    let colors = [
        RGBColor(255, 108, 10),
        RGBColor(31, 119, 180),
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(214, 39, 40),
    ];
    for (i, chain) in frame.iter().enumerate() {
        chart
            .draw_series(std::iter::once(PathElement::new(
                chain.iter().map(proj).collect::<Vec<_>>(),
                colors[i].stroke_width(3),
            )))
            .map_err(|x| e(x.to_string()))?;
    }
    Ok(())
}

/// A stored policy (a checkpoint or a compact final policy, of whichever
/// learner wrote it) as a deterministic policy, and the job state saved
/// with it.
pub fn load_policy(
    ckpt: &Path,
    num_envs: usize,
) -> Result<(BoxedPolicy, serde_json::Value), String> {
    let (learner, extra) = crate::rl::learner::load(ckpt, num_envs)?;
    let policy: BoxedPolicy =
        Box::new(move |o: &[f64; OBS_DIM]| super::trainer::act(learner.as_ref(), o));
    Ok((policy, extra))
}

/// The experiment file and final checkpoint of a job directory (or of the
/// checkpoint itself).
fn job_files(path: &Path) -> Result<(PathBuf, ExperimentConfig), String> {
    let ckpt = if path.join("final_policy").is_dir() {
        path.join("final_policy")
    } else if path.is_dir() && path.join("final.json").exists() {
        return Err(format!("{}: the job has no final_policy", path.display()));
    } else {
        path.to_path_buf()
    };
    let job_dir = ckpt
        .parent()
        .ok_or("checkpoint has no parent directory")?
        .to_path_buf();
    let exp_file = job_dir.join("../../experiment.yaml");
    let text = crate::io::read_yaml(&exp_file, "experiment file").map_err(|e| {
        format!("{e} (this takes a job directory of an experiment, RUN_DIR/ALG/seedK)")
    })?;
    let cfg: ExperimentConfig = serde_yaml_ng::from_str(&text)
        .map_err(|e| format!("experiment file {}: {e}", exp_file.display()))?;
    Ok((ckpt, cfg))
}

/// A finished job as stored: its experiment, final checkpoint, robot,
/// policy and FTG.
pub(crate) struct StoredJob {
    pub ckpt: PathBuf,
    pub cfg: ExperimentConfig,
    pub a1: Arc<A1>,
    pub policy: BoxedPolicy,
    pub ftg: Option<Arc<dyn TrajectoryGenerator>>,
}

impl StoredJob {
    pub fn load(path: &Path) -> Result<Self, String> {
        let (ckpt, cfg) = job_files(path)?;
        let a1 = Arc::new(A1::from_urdf(&cfg.env.sim.urdf).map_err(|e| e.to_string())?);
        let (policy, extra) = load_policy(&ckpt, cfg.num_envs)?;
        let state: JobState = serde_json::from_value(extra)
            .map_err(|e| format!("checkpoint {}: job state: {e}", ckpt.display()))?;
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
) -> Result<String, String> {
    use super::evaluation::{episodes_csv, evaluate_protocol};
    let job = StoredJob::load(path)?;
    let mut protocol = job.cfg.evaluation.clone();
    protocol.episodes = starts.unwrap_or(protocol.episodes);
    protocol.seed = seed.unwrap_or(protocol.seed);
    protocol.nominal = false;
    if protocol.episodes == 0 {
        return Err("--starts must be >= 1".into());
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
    std::fs::create_dir_all(&out_dir).map_err(|e| format!("{}: {e}", out_dir.display()))?;
    crate::io::write_atomic(
        &out_dir.join("episodes.csv"),
        episodes_csv(&e.episodes, protocol.min_speed).as_bytes(),
    )
    .map_err(|e| e.to_string())?;
    let line = serde_json::to_string(&e.summary).map_err(|e| e.to_string())?;
    crate::io::write_atomic(
        &out_dir.join("summary.json"),
        format!("{line}\n").as_bytes(),
    )
    .map_err(|e| e.to_string())?;
    Ok(line)
}

/// Loads the policy, FTG and environment of a job and renders it.
pub fn render(path: &Path, out: Option<&Path>) -> Result<Vec<PathBuf>, String> {
    crate::plot::register_fonts();
    let job = StoredJob::load(path)?;
    let job_dir = job.dir();
    let frames = record(&job.cfg.env, &job.a1, job.ftg.clone(), job.policy.as_ref())?;
    let out_dir = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| job_dir.join("render"));
    std::fs::create_dir_all(&out_dir).map_err(|e| format!("{}: {e}", out_dir.display()))?;
    let gif = out_dir.join("walk.gif");
    let io_err = |p: &Path, e: std::io::Error| format!("{}: {e}", p.display());
    let tmp = crate::io::temporary_keeping_extension(&gif).map_err(|e| io_err(&gif, e))?;
    {
        let root = BitMapBackend::gif(&tmp, (480, 300), 52)
            .map_err(|e| e.to_string())?
            .into_drawing_area();
        for (k, frame) in frames.iter().enumerate().step_by(2) {
            let x = frame[0][0][0] - 0.18;
            draw(
                &root,
                frame,
                (0, 2),
                false,
                x,
                &format!(
                    "side view, t = {:.2} s",
                    (k + 1) as f64 * job.cfg.env.sim.control_dt()
                ),
            )?;
            root.present().map_err(|e| e.to_string())?;
        }
    }
    crate::io::commit_temporary(&tmp, &gif).map_err(|e| io_err(&gif, e))?;
    let snap = out_dir.join("snapshots.png");
    let snap_tmp = crate::io::temporary_keeping_extension(&snap).map_err(|e| io_err(&snap, e))?;
    {
        let root = BitMapBackend::new(&snap_tmp, (1200, 320)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let areas = root.split_evenly((1, 3));
        let mid = &frames[frames.len() / 2];
        let cx = mid[0][0][0] - 0.18;
        let cy = (mid[0][0][1] + mid[0][1][1]) / 2.0;
        draw(&areas[0], mid, (0, 2), false, cx, "side")?;
        draw(&areas[1], mid, (1, 2), false, cy, "rear")?;
        draw(&areas[2], mid, (0, 2), true, cx, "left")?;
        root.present().map_err(|e| e.to_string())?;
    }
    crate::io::commit_temporary(&snap_tmp, &snap).map_err(|e| io_err(&snap, e))?;
    Ok(vec![gif, snap])
}
