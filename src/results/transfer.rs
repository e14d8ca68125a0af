//! `gaitlab transfer RUN_DIR`: a finished run's walking policies played in
//! MetaGym's real A1GymEnv (tests/metagym/play.py, MetaGym used as it is)
//! and, from the same starts, in gaitlab's own env. The policies trained in
//! gaitlab's env layer, so this measures how far they carry over to the
//! reference code: its sensors (latency, finite-difference velocities,
//! relative headings), its reset and its termination.
//!
//! The protocol, one for both sides:
//! - the policies: every finished job of the run whose committed held-out
//!   evaluation succeeds (`evaluation::seed_succeeds`);
//! - the starts: the run's held-out starts (`evaluation.start`, stream
//!   `evaluation.seed`), their headings only. MetaGym's reset takes a
//!   heading (`yaw=`) and nothing else, so gaitlab's side starts from the
//!   same headings with the joints and the base velocity unperturbed;
//! - an episode: at most `env.episode_steps` steps. gaitlab's ends at its
//!   own termination rules, MetaGym's when MetaGym says done (its
//!   `RewardShaping.terminate`: tilt, feet above the base, stuck, heading);
//! - success, trot success and speed: `evaluation::success`,
//!   `evaluation::trot_success` and `evaluation::summarise` on both sides'
//!   steps, so the two columns differ only in the world.
//!
//! Each job's episodes are kept in `OUT/ALG/seedK/transfer.json` (and, to
//! read, `gaitlab_episodes.csv` and `metagym_episodes.csv`); a job with a
//! record is not run again, so an interrupted run goes on where it stopped.
//! `OUT/transfer.{md,csv}` are made from the records.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use serde::{Deserialize, Serialize};

use super::export::{export_job, Format};
use super::render::StoredJob;
use super::run_log::RunLog;
use super::stats::{mean, sign_flip_test, wilson};
use super::table::{Cell, Column, Table};
use crate::env::Start;
use crate::experiment::error::{ExperimentError, Result};
use crate::experiment::evaluation::{
    episodes_csv, evaluate_from, held_out_starts, per_start, seed_succeeds, success, summarise,
    trot_success, EvalStep, EvalSummary,
};
use crate::experiment::job_dir::{finished_job_dirs, JobDir};
use crate::robot::MOTORS;

/// Where the MetaGym side runs.
#[derive(Debug, Clone)]
pub struct Options {
    pub python: String,
    /// tests/metagym/play.py.
    pub script: PathBuf,
    /// MetaGym's dynamics: `default` (A1GymEnv's, the paper's world) or
    /// `etgrl_train` (ETG-RL train.py's fixed dynamic_param).
    pub world: String,
    /// Threads for gaitlab's side (the numbers do not depend on them).
    pub threads: usize,
    /// The first this many held-out starts only (all: `None`); a record
    /// made with another count is refused rather than mixed in.
    pub starts: Option<usize>,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            python: "python3".into(),
            script: PathBuf::from("tests/metagym/play.py"),
            world: "default".into(),
            threads: 1,
            starts: None,
        }
    }
}

/// One policy's episodes on both sides, with its committed evaluation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JobTransfer {
    pub algorithm: String,
    pub seed: u64,
    /// MetaGym's world (`Options::world`).
    pub world: String,
    pub min_speed: f64,
    pub episode_steps: usize,
    /// The committed held-out evaluation (full starts), for reference.
    pub committed_success_rate: f64,
    pub committed_trot_success_rate: Option<f64>,
    /// The start headings, rad.
    pub headings: Vec<f64>,
    pub gaitlab: Vec<EvalSummary>,
    pub metagym: Vec<EvalSummary>,
}

impl JobTransfer {
    fn rate(episodes: &[EvalSummary], ok: fn(&EvalSummary, f64) -> bool, min_speed: f64) -> f64 {
        let n = episodes.iter().filter(|e| ok(e, min_speed)).count();
        n as f64 / episodes.len().max(1) as f64
    }

    pub fn success(&self, metagym: bool) -> f64 {
        Self::rate(self.side(metagym), success, self.min_speed)
    }

    pub fn trot_success(&self, metagym: bool) -> f64 {
        Self::rate(self.side(metagym), trot_success, self.min_speed)
    }

    pub fn speed(&self, metagym: bool) -> f64 {
        mean(
            &self
                .side(metagym)
                .iter()
                .map(|e| e.speed)
                .collect::<Vec<_>>(),
        )
    }

    fn side(&self, metagym: bool) -> &[EvalSummary] {
        if metagym {
            &self.metagym
        } else {
            &self.gaitlab
        }
    }

    /// MetaGym's episodes by end: `time_limit`, or `metagym_done` with the
    /// median step it came at.
    fn metagym_ends(&self) -> String {
        let mut done: Vec<usize> = self
            .metagym
            .iter()
            .filter(|e| e.end != "time_limit")
            .map(|e| e.length)
            .collect();
        let limit = self.metagym.len() - done.len();
        if done.is_empty() {
            return format!("time_limit {limit}");
        }
        done.sort_unstable();
        let median = done[done.len() / 2];
        format!(
            "time_limit {limit}, metagym_done {} (median step {median})",
            done.len()
        )
    }
}

/// The record's file in a job's output directory.
pub const RECORD: &str = "transfer.json";

/// Runs every walking policy of `run_dir` not yet recorded under `out`,
/// then writes `out/transfer.{md,csv}`; returns the files written.
/// Each policy's start and end are told on stderr and in `out/transfer.log`.
pub fn run(run_dir: &Path, out: &Path, options: &Options) -> Result<Vec<PathBuf>> {
    crate::io::create_dir(out).map_err(|e| ExperimentError::at(out, e))?;
    let log = RunLog::new(&out.join("transfer.log"));
    let mut records = Vec::new();
    let dirs = finished_job_dirs(run_dir)?;
    for (i, dir) in dirs.iter().enumerate() {
        let (job_dir, job) = JobDir::parse(dir)?;
        let held_out = job_dir.final_record()?.held_out;
        if held_out.episodes == 0 || !seed_succeeds(held_out.success_rate) {
            continue;
        }
        let dest = out
            .join(job.algorithm.name())
            .join(format!("seed{}", job.seed));
        let path = dest.join(RECORD);
        let wanted = options
            .starts
            .unwrap_or(held_out.episodes)
            .min(held_out.episodes);
        let t = if path.is_file() {
            read_record(&path, options, wanted)?
        } else {
            let at = format!("[{}/{}] {}", i + 1, dirs.len(), job.id());
            log.line(&format!("{at}: gaitlab and MetaGym"), None)?;
            let t = transfer_job(dir, &dest, options, held_out.trot_success_rate)?;
            log.line(
                &format!(
                    "{at}: success gaitlab {:.2}, MetaGym {:.2}",
                    t.success(false),
                    t.success(true)
                ),
                None,
            )?;
            write_record(&dest, &t)?;
            t
        };
        records.push(t);
    }
    if records.is_empty() {
        return Err(ExperimentError::Invalid(format!(
            "{}: no finished job with a successful held-out evaluation to transfer",
            run_dir.display()
        )));
    }
    let table = table(&records);
    let md = out.join("transfer.md");
    let csv = out.join("transfer.csv");
    write(&md, &markdown(run_dir, &records, &table))?;
    write(&csv, &table.csv())?;
    Ok(vec![md, csv])
}

/// A policy's record, refused unless made in the world and from the number
/// of starts asked for.
fn read_record(path: &Path, options: &Options, wanted: usize) -> Result<JobTransfer> {
    let text = crate::io::read_record(path).map_err(|e| ExperimentError::at(path, e))?;
    let t: JobTransfer = serde_json::from_str(&text)
        .map_err(|e| ExperimentError::file("transfer record", path, e))?;
    if t.world != options.world || t.headings.len() != wanted {
        return Err(ExperimentError::file(
            "transfer record",
            path,
            format!(
                "made in world `{}` from {} starts, asked for `{}` from {wanted}; \
                 remove it or choose another --out",
                t.world,
                t.headings.len(),
                options.world
            ),
        ));
    }
    Ok(t)
}

/// A policy's episodes, both sides as CSV to read, then the record (last:
/// its presence marks the policy done).
fn write_record(dest: &Path, t: &JobTransfer) -> Result<()> {
    for (name, side) in [("gaitlab", &t.gaitlab), ("metagym", &t.metagym)] {
        let path = dest.join(format!("{name}_episodes.csv"));
        write(&path, &episodes_csv(side, t.min_speed))?;
    }
    let json = serde_json::to_string_pretty(t).map_err(ExperimentError::internal)?;
    write(&dest.join(RECORD), &json)
}

fn write(path: &Path, text: &str) -> Result<()> {
    crate::io::create_dir(crate::io::parent_of(path)).map_err(|e| ExperimentError::at(path, e))?;
    crate::io::write_atomic(path, text.as_bytes()).map_err(|e| ExperimentError::at(path, e))
}

/// Both sides of one job.
fn transfer_job(
    dir: &Path,
    dest: &Path,
    options: &Options,
    committed_trot: Option<f64>,
) -> Result<JobTransfer> {
    let job = StoredJob::load(dir)?;
    let (job_dir, id) = JobDir::parse(dir)?;
    let protocol = &job.cfg.evaluation;
    let headings: Vec<f64> = held_out_starts(&protocol.start, protocol.episodes, protocol.seed)
        .iter()
        .map(|s| s.yaw)
        .take(options.starts.unwrap_or(usize::MAX))
        .collect();
    let starts: Vec<Start> = headings
        .iter()
        .map(|&yaw| Start {
            joint_offsets: [0.0; MOTORS],
            yaw,
            base_velocity: [0.0; 6],
        })
        .collect();
    let gaitlab = per_start(&starts, options.threads, |s| {
        evaluate_from(
            &job.cfg.env,
            &job.a1,
            job.ftg.clone(),
            job.policy.as_ref(),
            s,
        )
        .map(|(summary, _)| summary)
    })?;
    let metagym = metagym_side(dir, dest, options, &headings, job.cfg.env.episode_steps)?;
    let dt = job.cfg.env.sim.control_dt();
    let metagym = metagym
        .iter()
        .map(|e| {
            summarise(
                &e.steps,
                e.start_x,
                e.episode_return,
                Default::default(),
                e.end,
                e.fell,
                dt,
            )
        })
        .collect();
    Ok(JobTransfer {
        algorithm: id.algorithm.name().to_string(),
        seed: id.seed,
        world: options.world.clone(),
        min_speed: protocol.min_speed,
        episode_steps: job.cfg.env.episode_steps,
        committed_success_rate: job_dir.final_record()?.held_out.success_rate,
        committed_trot_success_rate: committed_trot,
        headings,
        gaitlab,
        metagym,
    })
}

/// One MetaGym episode as play.py recorded it.
struct Episode {
    /// The base's x after MetaGym's reset (play.py's step-0 row).
    start_x: f64,
    steps: Vec<EvalStep>,
    episode_return: f64,
    end: &'static str,
    fell: bool,
}

/// Exports the policy, runs play.py from each heading, reads its rows.
fn metagym_side(
    dir: &Path,
    dest: &Path,
    options: &Options,
    headings: &[f64],
    episode_steps: usize,
) -> Result<Vec<Episode>> {
    crate::io::create_dir(dest).map_err(|e| ExperimentError::at(dest, e))?;
    let scratch = dest.join(".play");
    crate::io::create_dir(&scratch).map_err(|e| ExperimentError::at(&scratch, e))?;
    let policy = export_job(dir, Some(&scratch.join("policy.npz")), Format::Npz)?;
    let yaws = scratch.join("headings.csv");
    let lines: String = headings.iter().map(|y| format!("{y:e}\n")).collect();
    write(&yaws, &lines)?;
    let rows = scratch.join("metagym.csv");
    let output = Command::new(&options.python)
        .arg(&options.script)
        .arg("--policy")
        .arg(&policy)
        .arg("--yaws")
        .arg(&yaws)
        .args(["--episode-steps", &episode_steps.to_string()])
        .args(["--world", &options.world])
        .arg("--out")
        .arg(&rows)
        .output()
        .map_err(|e| ExperimentError::Invalid(format!("cannot run {}: {e}", options.python)))?;
    if !output.status.success() {
        return Err(ExperimentError::Invalid(format!(
            "MetaGym play failed ({}; `bash .ci/setup` installs metagym): {}",
            options.script.display(),
            String::from_utf8_lossy(&output.stderr).trim()
        )));
    }
    let episodes = read_rows(&rows, headings.len(), episode_steps)?;
    std::fs::remove_dir_all(&scratch).map_err(|e| ExperimentError::at(&scratch, e))?;
    Ok(episodes)
}

/// play.py's rows, one episode per heading.
fn read_rows(path: &Path, episodes: usize, episode_steps: usize) -> Result<Vec<Episode>> {
    let refused = |detail: String| ExperimentError::file("MetaGym rows", path, detail);
    let text = crate::io::read_record(path).map_err(|e| ExperimentError::at(path, e))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let columns = Columns::of(&header, path)?;
    let mut out: Vec<Episode> = (0..episodes)
        .map(|_| Episode {
            start_x: f64::NAN,
            steps: Vec::new(),
            episode_return: 0.0,
            end: "time_limit",
            fell: false,
        })
        .collect();
    for (i, line) in lines.enumerate() {
        let v: Vec<f64> = line
            .split(',')
            .map(|c| c.parse::<f64>())
            .collect::<std::result::Result<_, _>>()
            .map_err(|e| refused(format!("row {}: {e}", i + 2)))?;
        if v.len() != header.len() {
            let cells = format!("{} cells for {} columns", v.len(), header.len());
            return Err(refused(format!("row {}: {cells}", i + 2)));
        }
        let e = out
            .get_mut(v[columns.episode] as usize)
            .ok_or_else(|| refused(format!("row {}: episode {}", i + 2, v[columns.episode])))?;
        columns.add(&v, e);
    }
    for (i, e) in out.iter().enumerate() {
        if e.start_x.is_nan() || e.steps.is_empty() || (!e.fell && e.steps.len() != episode_steps) {
            return Err(refused(format!(
                "episode {i}: no reset row, or {} steps and neither done nor {episode_steps}",
                e.steps.len()
            )));
        }
    }
    Ok(out)
}

/// Where play.py's columns are.
struct Columns {
    episode: usize,
    step: usize,
    done: usize,
    reward: usize,
    t: usize,
    x: usize,
    qx: usize,
    roll: usize,
    wx: usize,
    foot: usize,
    contact: usize,
}

impl Columns {
    /// The columns of play.py's rows (`path`, for the error) by name.
    fn of(header: &[&str], path: &Path) -> Result<Self> {
        let col = |name: &str| {
            header.iter().position(|h| *h == name).ok_or_else(|| {
                ExperimentError::file("MetaGym rows", path, format!("no column `{name}`"))
            })
        };
        Ok(Self {
            episode: col("episode")?,
            step: col("step")?,
            done: col("done")?,
            reward: col("reward")?,
            t: col("t")?,
            x: col("x")?,
            qx: col("qx")?,
            roll: col("roll")?,
            wx: col("wx")?,
            foot: col("foot0_x")?,
            contact: col("contact0")?,
        })
    }

    /// Row `v` into its episode: the reset row gives the start, a step row
    /// a step.
    fn add(&self, v: &[f64], e: &mut Episode) {
        let three = |c: usize| [v[c], v[c + 1], v[c + 2]];
        if v[self.step] == 0.0 {
            e.start_x = v[self.x];
            return;
        }
        let q = self.qx;
        let rotation = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
            v[q + 3],
            v[q],
            v[q + 1],
            v[q + 2],
        ));
        e.steps.push(EvalStep::from_world(
            v[self.t],
            three(self.x),
            &rotation,
            three(self.roll),
            three(self.wx),
            std::array::from_fn(|f| three(self.foot + 3 * f)),
            std::array::from_fn(|f| v[self.contact + f] == 1.0),
        ));
        e.episode_return += v[self.reward];
        if v[self.done] == 1.0 {
            e.end = "metagym_done";
            e.fell = true;
        }
    }
}

/// Per policy, then per arm (paired over its seeds), then all policies.
fn table(records: &[JobTransfer]) -> Table {
    let mut t = Table::new(vec![
        Column::text("policy", "policy"),
        Column::number("policies", "policies"),
        Column::number(
            "committed_success",
            "committed held-out success (full starts)",
        ),
        Column::number("gaitlab_success", "gaitlab success"),
        Column::number("metagym_success", "MetaGym success"),
        Column::number("success_p", "paired p, success"),
        Column::number("gaitlab_trot_success", "gaitlab trot success"),
        Column::number("metagym_trot_success", "MetaGym trot success"),
        Column::number("trot_success_p", "paired p, trot success"),
        Column::number("gaitlab_speed", "gaitlab speed (m/s)"),
        Column::number("metagym_speed", "MetaGym speed (m/s)"),
        Column::text("metagym_ends", "MetaGym ends"),
    ]);
    for r in records {
        t.push(vec![
            Cell::text(format!("{}/seed{}", r.algorithm, r.seed)),
            Cell::count(1),
            Cell::number(r.committed_success_rate, 2),
            Cell::number(r.success(false), 2),
            Cell::number(r.success(true), 2),
            Cell::text(""),
            Cell::number(r.trot_success(false), 2),
            Cell::number(r.trot_success(true), 2),
            Cell::text(""),
            Cell::number(r.speed(false), 3),
            Cell::number(r.speed(true), 3),
            Cell::text(r.metagym_ends()),
        ]);
    }
    let mut arms: BTreeMap<&str, Vec<&JobTransfer>> = BTreeMap::new();
    for r in records {
        arms.entry(&r.algorithm).or_default().push(r);
    }
    let all: Vec<&JobTransfer> = records.iter().collect();
    let groups = arms
        .iter()
        .map(|(arm, g)| (format!("{arm} (all seeds)"), g.clone()))
        .chain(std::iter::once(("all policies".to_string(), all)));
    for (name, g) in groups {
        t.push(summary_row(name, &g));
    }
    t
}

/// A group's means over its policies, each side, and the exact sign-flip
/// test of the per-policy differences (an observation for one policy).
fn summary_row(name: String, g: &[&JobTransfer]) -> Vec<Cell> {
    let of = |f: &dyn Fn(&JobTransfer) -> f64| g.iter().map(|r| f(r)).collect::<Vec<f64>>();
    let paired = |a: Vec<f64>, b: Vec<f64>| {
        if g.len() < 2 {
            return Cell::text("n = 1");
        }
        let d: Vec<f64> = a.iter().zip(&b).map(|(x, y)| y - x).collect();
        let p = sign_flip_test(&d);
        Cell::both(format!("{p}"), format!("{p:.3}"))
    };
    let mean_of = |f: &dyn Fn(&JobTransfer) -> f64| Cell::number(mean(&of(f)), 3);
    let (walk_g, walk_m) = (of(&|r| r.success(false)), of(&|r| r.success(true)));
    let (trot_g, trot_m) = (
        of(&|r| r.trot_success(false)),
        of(&|r| r.trot_success(true)),
    );
    let walking = g.iter().filter(|r| seed_succeeds(r.success(true))).count();
    let interval = if g.len() < 2 {
        " (n = 1, an observation)".to_string()
    } else {
        let (lo, hi) = wilson(walking, g.len(), 1.96);
        format!(" [{lo:.2}, {hi:.2}]")
    };
    vec![
        Cell::text(format!(
            "**{name}**: {walking} of {} walk in MetaGym{interval}",
            g.len()
        )),
        Cell::count(g.len()),
        mean_of(&|r| r.committed_success_rate),
        Cell::number(mean(&walk_g), 3),
        Cell::number(mean(&walk_m), 3),
        paired(walk_g, walk_m),
        Cell::number(mean(&trot_g), 3),
        Cell::number(mean(&trot_m), 3),
        paired(trot_g, trot_m),
        mean_of(&|r| r.speed(false)),
        mean_of(&|r| r.speed(true)),
        Cell::text(""),
    ]
}

fn markdown(run_dir: &Path, records: &[JobTransfer], table: &Table) -> String {
    let r = &records[0];
    format!(
        "# Transfer to MetaGym's A1GymEnv: {run}\n\n\
         Every policy of `{run}` whose committed held-out evaluation succeeds, played from \
         the headings of its {n} held-out starts in MetaGym's real A1GymEnv (world `{world}`, \
         tests/metagym/play.py: MetaGym's sensors, reset and termination, the policy's own \
         generator added as MetaGym's ETG wrapper adds it) and, from the same headings, in \
         gaitlab's env. MetaGym's reset takes a heading and nothing else, so both sides start \
         with the joints and base velocity unperturbed; the committed column is the full \
         held-out protocol, for reference. An episode succeeds when it reaches {steps} steps \
         without an end at a mean forward speed of at least {speed} m/s (MetaGym's ends are \
         its own: tilt, feet above the base, stuck, heading); a trot success also trots \
         (`gaitlab::gait`). A policy walks when at least half its starts succeed; the \
         interval is Wilson's (95 %). Paired p: two-sided exact sign-flip test of the \
         per-policy differences (MetaGym less gaitlab) in success probability; a group of \
         one policy is an observation. Made by `gaitlab transfer {run}`; the episodes are \
         in each policy's `transfer.json`.\n\n{table}",
        run = run_dir.display(),
        n = r.headings.len(),
        world = r.world,
        steps = r.episode_steps,
        speed = r.min_speed,
        table = table.markdown(),
    )
}
