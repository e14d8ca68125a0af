//! The cross-check against pybullet: the same URDF, engine settings and joint
//! targets, run by gaitlab and by pybullet (`tests/pybullet/replay.py`), and
//! the divergence between the two trajectories over time; gaitlab's MuJoCo
//! world against MuJoCo's own Python bindings (`tests/mujoco/replay.py`) on
//! the model it compiled; and the two engines side by side (`engines.rs`).

pub mod engines;
pub mod env_layer;
mod report;

use std::path::{Path, PathBuf};
use std::process::Command;

use serde::Serialize;

use crate::robot::run::{run_drive, write_trajectory_csv};
use crate::robot::scenario::{self, Drive};
use crate::robot::{QuadrupedSim, SimSetup};

pub use report::write_report;

/// One scenario: a start height and what drives the joints.
#[derive(Debug, Clone)]
pub struct Scenario {
    pub name: &'static str,
    pub base_height: f64,
    pub drive: Drive,
}

/// The cross-check's scenarios at the setup's control step.
pub fn scenarios(setup: &SimSetup, seed: u64) -> Vec<Scenario> {
    let dt = setup.control_dt();
    let steps = |seconds: f64| (seconds / dt).round() as usize;
    let pose = &setup.initial_pose;
    vec![
        Scenario {
            name: "drop",
            base_height: 0.4,
            drive: Drive::Targets(scenario::stand(pose, steps(2.0))),
        },
        Scenario {
            name: "stand",
            base_height: setup.base_height,
            drive: Drive::Targets(scenario::stand(pose, steps(2.0))),
        },
        Scenario {
            name: "trot",
            base_height: setup.base_height,
            drive: Drive::Targets(scenario::trot(pose, steps(5.0), dt, 0.5)),
        },
        Scenario {
            name: "collapse",
            base_height: setup.base_height,
            drive: Drive::Limp(steps(2.0)),
        },
        Scenario {
            name: "random",
            base_height: setup.base_height,
            drive: Drive::Targets(scenario::smooth_random(pose, steps(5.0), dt, seed)),
        },
    ]
}

/// Which simulator runs a side.
#[derive(Debug, Clone, PartialEq)]
pub enum Engine {
    Gaitlab,
    /// pybullet driven by `tests/pybullet/replay.py` from the side's settings.
    Pybullet,
    /// MetaGym's real A1 env (`tests/metagym/metagym_env.py`), one of its
    /// worlds: "default" or "etgrl_train". Settings are MetaGym's own.
    MetaGym(String),
    /// MuJoCo's official Python bindings (`tests/mujoco/replay.py`) on the
    /// MJCF gaitlab's MuJoCo world compiles from the side's settings.
    MujocoPython,
}

/// Which simulator, with which settings, on which URDF.
#[derive(Debug, Clone)]
pub struct Side {
    pub label: String,
    pub engine: Engine,
    pub setup: SimSetup,
}

/// A comparison of two sides.
#[derive(Debug, Clone)]
pub struct Comparison {
    pub label: String,
    pub a: Side,
    pub b: Side,
    /// Whether the tests hold this comparison to the tight bounds.
    pub asserted: bool,
}

/// Per-step divergence between two trajectories of one scenario.
#[derive(Debug, Clone, Serialize)]
pub struct Divergence {
    pub time: Vec<f64>,
    /// |base position difference|, m.
    pub position: Vec<f64>,
    /// max over roll, pitch, yaw of |difference|, rad (yaw wrapped).
    pub orientation: Vec<f64>,
    /// RMS over the 12 joints of the angle difference, rad.
    pub joint_rms: Vec<f64>,
    /// Feet whose contact flag agrees, out of 4.
    pub contacts_agree: Vec<u8>,
}

/// Summary of one scenario of one comparison.
#[derive(Debug, Clone, Serialize)]
pub struct ScenarioSummary {
    pub scenario: String,
    pub steps: usize,
    pub max_position_error: f64,
    pub max_orientation_error: f64,
    pub max_joint_rms: f64,
    pub final_height_error: f64,
    pub forward_a: f64,
    pub forward_b: f64,
    /// |forward_a - forward_b| / max(|forward_b|, 1 cm).
    pub forward_relative_error: f64,
    pub mean_height_a: f64,
    pub mean_height_b: f64,
    pub contact_agreement: f64,
    /// First control step (1-based) at which any column differs; none:
    /// the two trajectories are bitwise equal.
    pub first_difference: Option<usize>,
    /// Column that differs most at the first differing step.
    pub first_difference_column: Option<String>,
    /// Largest |difference| over every column and step.
    pub max_difference: f64,
    #[serde(skip)]
    pub divergence: Divergence,
}

#[derive(Debug, Clone, Serialize)]
pub struct ComparisonResult {
    pub label: String,
    pub a: String,
    pub b: String,
    pub asserted: bool,
    pub scenarios: Vec<ScenarioSummary>,
}

/// A trajectory CSV as written by `gaitlab sim` and replay.py.
#[derive(Debug, Clone)]
pub struct Trajectory {
    pub header: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Trajectory {
    pub fn read(path: &Path) -> anyhow::Result<Self> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        let mut lines = text.lines();
        let header: Vec<String> = lines
            .next()
            .ok_or_else(|| anyhow::anyhow!("{}: empty", path.display()))?
            .split(',')
            .map(str::to_string)
            .collect();
        let mut rows = Vec::new();
        for (i, line) in lines.enumerate() {
            let row: Result<Vec<f64>, _> = line.split(',').map(str::parse::<f64>).collect();
            let row =
                row.map_err(|e| anyhow::anyhow!("{}: line {}: {e}", path.display(), i + 2))?;
            if row.len() != header.len() {
                return Err(anyhow::anyhow!(
                    "{}: line {}: {} columns, header has {}",
                    path.display(),
                    i + 2,
                    row.len(),
                    header.len()
                ));
            }
            rows.push(row);
        }
        Ok(Self { header, rows })
    }

    pub(crate) fn col(&self, name: &str) -> anyhow::Result<usize> {
        self.header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| anyhow::anyhow!("trajectory has no column '{name}'"))
    }
}

/// |u - v| of one CSV cell; a NaN on one side only is an infinite
/// difference, NaN on both sides agrees.
pub(crate) fn column_difference(u: f64, v: f64) -> f64 {
    match (u.is_nan(), v.is_nan()) {
        (true, true) => 0.0,
        (false, false) => (u - v).abs(),
        _ => f64::INFINITY,
    }
}

fn wrap(a: f64) -> f64 {
    (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
}

/// Divergence and summary of trajectory `a` against `b`.
pub fn compare(name: &str, a: &Trajectory, b: &Trajectory) -> anyhow::Result<ScenarioSummary> {
    if a.header != b.header {
        return Err(anyhow::anyhow!(
            "{name}: the two trajectories have different columns"
        ));
    }
    if a.rows.len() != b.rows.len() {
        return Err(anyhow::anyhow!(
            "{name}: {} rows against {}",
            a.rows.len(),
            b.rows.len()
        ));
    }
    let (x, z) = (a.col("x")?, a.col("z")?);
    let d = divergence(a, b)?;
    let (first_difference, first_difference_column, max_difference) = first_difference(a, b);
    let n = a.rows.len().max(1) as f64;
    let max = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
    let start_x = |t: &Trajectory| t.rows.first().map(|r| r[x]).unwrap_or(0.0);
    let forward = |t: &Trajectory| t.rows.last().map(|r| r[x]).unwrap_or(0.0) - start_x(t);
    let mean_height = |t: &Trajectory| t.rows.iter().map(|r| r[z]).sum::<f64>() / n;
    let (fa, fb) = (forward(a), forward(b));
    Ok(ScenarioSummary {
        scenario: name.to_string(),
        steps: a.rows.len(),
        max_position_error: max(&d.position),
        max_orientation_error: max(&d.orientation),
        max_joint_rms: max(&d.joint_rms),
        final_height_error: a
            .rows
            .last()
            .zip(b.rows.last())
            .map(|(ra, rb)| (ra[z] - rb[z]).abs())
            .unwrap_or(0.0),
        forward_a: fa,
        forward_b: fb,
        forward_relative_error: (fa - fb).abs() / fb.abs().max(0.01),
        mean_height_a: mean_height(a),
        mean_height_b: mean_height(b),
        contact_agreement: d.contacts_agree.iter().map(|&c| c as f64).sum::<f64>() / (4.0 * n),
        first_difference,
        first_difference_column,
        max_difference,
        divergence: d,
    })
}

/// The per-step divergence of two trajectories with the same columns.
fn divergence(a: &Trajectory, b: &Trajectory) -> anyhow::Result<Divergence> {
    let (x, roll, q0, c0) = (a.col("x")?, a.col("roll")?, a.col("q0")?, a.col("c_FR")?);
    let mut d = Divergence {
        time: vec![],
        position: vec![],
        orientation: vec![],
        joint_rms: vec![],
        contacts_agree: vec![],
    };
    for (ra, rb) in a.rows.iter().zip(&b.rows) {
        d.time.push(ra[0]);
        d.position.push(
            (0..3)
                .map(|i| (ra[x + i] - rb[x + i]).powi(2))
                .sum::<f64>()
                .sqrt(),
        );
        d.orientation.push(
            (0..3)
                .map(|i| wrap(ra[roll + i] - rb[roll + i]).abs())
                .fold(0.0, f64::max),
        );
        d.joint_rms.push(
            ((0..12)
                .map(|i| (ra[q0 + i] - rb[q0 + i]).powi(2))
                .sum::<f64>()
                / 12.0)
                .sqrt(),
        );
        d.contacts_agree
            .push((0..4).filter(|&i| ra[c0 + i] == rb[c0 + i]).count() as u8);
    }
    Ok(d)
}

/// The first control step (1-based) at which any column differs, that
/// column, and the largest difference over every column and step.
fn first_difference(a: &Trajectory, b: &Trajectory) -> (Option<usize>, Option<String>, f64) {
    let mut first_difference = None;
    let mut first_difference_column = None;
    let mut max_difference = 0.0f64;
    for (i, (ra, rb)) in a.rows.iter().zip(&b.rows).enumerate() {
        let (col, worst) = ra
            .iter()
            .zip(rb)
            .map(|(&u, &v)| column_difference(u, v))
            .enumerate()
            .fold((0, 0.0f64), |m, (k, d)| if d > m.1 { (k, d) } else { m });
        if first_difference.is_none() && worst > 0.0 {
            first_difference = Some(i + 1);
            first_difference_column = Some(a.header[col].clone());
        }
        max_difference = max_difference.max(worst);
    }
    (first_difference, first_difference_column, max_difference)
}

/// Where the pybullet side lives and how to call it.
#[derive(Debug, Clone)]
pub struct Pybullet {
    pub python: String,
    pub script: PathBuf,
    /// The MetaGym driver (`--metagym`).
    pub metagym_script: PathBuf,
    /// The MuJoCo bindings' driver (`--mujoco`).
    pub mujoco_script: PathBuf,
}

impl Default for Pybullet {
    fn default() -> Self {
        Self {
            python: "python3".into(),
            script: PathBuf::from("tests/pybullet/replay.py"),
            metagym_script: PathBuf::from("tests/metagym/metagym_env.py"),
            mujoco_script: PathBuf::from("tests/mujoco/replay.py"),
        }
    }
}

impl Pybullet {
    /// pybullet's own description of a robot (`pybullet_data/NAME/NAME.urdf`,
    /// the A1's and the Aliengo's), from the installed wheel.
    pub fn data_urdf(&self, name: &str) -> anyhow::Result<PathBuf> {
        let code = format!(
            "import pybullet_data, os; print(os.path.join(pybullet_data.getDataPath(), '{name}', '{name}.urdf'))"
        );
        let out = Command::new(&self.python)
            .args(["-c", &code])
            .output()
            .map_err(|e| anyhow::anyhow!("cannot run {}: {e}", self.python))?;
        if !out.status.success() {
            return Err(anyhow::anyhow!(
                "pybullet is not installed for {} (run `bash .ci/setup`): {}",
                self.python,
                String::from_utf8_lossy(&out.stderr).trim()
            ));
        }
        Ok(PathBuf::from(String::from_utf8_lossy(&out.stdout).trim()))
    }

    /// Runs a Python side to completion; its stderr goes into the error.
    pub(crate) fn run(&self, mut cmd: Command, what: &str, script: &Path) -> anyhow::Result<()> {
        let result = cmd
            .output()
            .map_err(|e| anyhow::anyhow!("cannot run {}: {e}", self.python))?;
        if !result.status.success() {
            return Err(anyhow::anyhow!(
                "{what} failed ({}): {}",
                script.display(),
                String::from_utf8_lossy(&result.stderr).trim()
            ));
        }
        Ok(())
    }

    fn metagym(&self, world: &str, targets: &Path, out: &Path) -> anyhow::Result<()> {
        let mut cmd = Command::new(&self.python);
        cmd.arg(&self.metagym_script)
            .args(["--world", world, "--targets"])
            .arg(targets)
            .arg("--out")
            .arg(out);
        let what = "MetaGym run (`bash .ci/setup` installs metagym)";
        self.run(cmd, what, &self.metagym_script)
    }

    /// MuJoCo's Python bindings on `mjcf`, started as `settings` says.
    fn mujoco(
        &self,
        settings: &Path,
        mjcf: &Path,
        drive: &Drive,
        targets: &Path,
        out: &Path,
    ) -> anyhow::Result<()> {
        let mut cmd = Command::new(&self.python);
        cmd.arg(&self.mujoco_script)
            .arg("--settings")
            .arg(settings)
            .arg("--mjcf")
            .arg(mjcf)
            .arg("--out")
            .arg(out);
        match drive {
            Drive::Targets(_) => cmd.arg("--targets").arg(targets),
            Drive::Limp(n) => cmd.arg("--limp").arg(n.to_string()),
        };
        let what = "MuJoCo replay (`bash .ci/setup` builds MuJoCo's Python bindings)";
        self.run(cmd, what, &self.mujoco_script)
    }

    /// The MuJoCo bindings' and library's versions, as the driver reports them.
    pub fn mujoco_versions(&self) -> anyhow::Result<String> {
        let out = Command::new(&self.python)
            .arg(&self.mujoco_script)
            .arg("--version")
            .output()
            .map_err(|e| anyhow::anyhow!("cannot run {}: {e}", self.python))?;
        if !out.status.success() {
            return Err(anyhow::anyhow!(
                "MuJoCo's Python bindings are not installed for {} (run `bash .ci/setup`): {}",
                self.python,
                String::from_utf8_lossy(&out.stderr).trim()
            ));
        }
        Ok(String::from_utf8_lossy(&out.stdout).trim().to_string())
    }

    fn replay(
        &self,
        settings: &Path,
        drive: &Drive,
        targets: &Path,
        out: &Path,
    ) -> anyhow::Result<()> {
        let mut cmd = Command::new(&self.python);
        cmd.arg(&self.script)
            .arg("--settings")
            .arg(settings)
            .arg("--out")
            .arg(out);
        match drive {
            Drive::Targets(_) => cmd.arg("--targets").arg(targets),
            Drive::Limp(n) => cmd.arg("--limp").arg(n.to_string()),
        };
        self.run(cmd, "pybullet replay", &self.script)
    }
}

/// Runs one side on one scenario; returns the trajectory CSV path.
fn run_side(
    side: &Side,
    scenario: &Scenario,
    dir: &Path,
    pybullet: &Pybullet,
) -> anyhow::Result<PathBuf> {
    let tag = format!("{}_{}", side.label, scenario.name);
    let mut setup = side.setup.clone();
    setup.base_height = scenario.base_height;
    let settings = dir.join(format!("{tag}.settings.yaml"));
    let yaml = serde_yaml_ng::to_string(&setup).map_err(anyhow::Error::msg)?;
    crate::io::write_atomic(&settings, yaml.as_bytes())
        .map_err(|e| anyhow::anyhow!("{}: {e}", settings.display()))?;
    let targets = dir.join(format!("{}.targets.csv", scenario.name));
    if let Drive::Targets(rows) = &scenario.drive {
        scenario::write_targets_csv(&targets, rows)
            .map_err(|e| anyhow::anyhow!("{}: {e}", targets.display()))?;
    }
    let out = dir.join(format!("{tag}.csv"));
    match &side.engine {
        Engine::Pybullet => pybullet.replay(&settings, &scenario.drive, &targets, &out)?,
        Engine::MetaGym(world) => match &scenario.drive {
            Drive::Targets(_) => pybullet.metagym(world, &targets, &out)?,
            Drive::Limp(_) => {
                return Err(anyhow::anyhow!(
                    "{}: MetaGym's env takes joint targets, not limp steps",
                    scenario.name
                ))
            }
        },
        Engine::MujocoPython => {
            let sim = QuadrupedSim::from_setup(&setup).map_err(anyhow::Error::msg)?;
            let crate::sim::World::Mujoco(world) = sim.world() else {
                return Err(anyhow::anyhow!(
                    "{tag}: MuJoCo's bindings run a MuJoCo world; the settings name Bullet's"
                ));
            };
            let mjcf = dir.join(format!("{tag}.mjcf.xml"));
            crate::io::write_atomic(&mjcf, world.mjcf().as_bytes())
                .map_err(|e| anyhow::anyhow!("{}: {e}", mjcf.display()))?;
            pybullet.mujoco(&settings, &mjcf, &scenario.drive, &targets, &out)?
        }
        Engine::Gaitlab => {
            let mut sim = QuadrupedSim::from_setup(&setup).map_err(anyhow::Error::msg)?;
            let states = run_drive(&mut sim, &scenario.drive).map_err(anyhow::Error::msg)?;
            write_trajectory_csv(&out, &states)
                .map_err(|e| anyhow::anyhow!("{}: {e}", out.display()))?;
        }
    }
    Ok(out)
}

/// The standard comparisons of the robot `base` simulates: gaitlab against
/// pybullet on the project's asset and on pybullet's own description of the
/// robot (`pybullet_urdf`); the asset against the description; and, with
/// `fast_build`, gaitlab's fast build (no broadphase self pairs, no disabled
/// motor rows) against pybullet, reported but not asserted.
pub fn standard_comparisons(
    base: &SimSetup,
    pybullet_urdf: &Path,
    fast_build: bool,
) -> Vec<Comparison> {
    let asset = base.clone();
    let description = SimSetup {
        urdf: pybullet_urdf.to_path_buf(),
        ..base.clone()
    };
    let ours = base.urdf.display().to_string();
    let theirs = pybullet_urdf
        .iter()
        .rev()
        .take(3)
        .collect::<Vec<_>>()
        .into_iter()
        .rev()
        .collect::<PathBuf>()
        .display()
        .to_string();
    let name = base
        .urdf
        .file_stem()
        .map_or("robot".into(), |s| s.to_string_lossy().to_string());
    let mut fast = base.clone();
    fast.import.broadphase_self_pairs = false;
    fast.import.disabled_motor_rows = false;
    let side = |label: &str, pybullet: bool, setup: &SimSetup| Side {
        label: format!("{label}-{name}"),
        engine: if pybullet {
            Engine::Pybullet
        } else {
            Engine::Gaitlab
        },
        setup: setup.clone(),
    };
    let mut comparisons = vec![
        Comparison {
            label: format!("gaitlab vs pybullet, {ours}"),
            a: side("gaitlab-asset", false, &asset),
            b: side("pybullet-asset", true, &asset),
            asserted: true,
        },
        Comparison {
            label: format!("gaitlab vs pybullet, {theirs}"),
            a: side("gaitlab-pbdata", false, &description),
            b: side("pybullet-pbdata", true, &description),
            asserted: true,
        },
        Comparison {
            label: format!("{ours} vs {theirs}, both in pybullet"),
            a: side("pybullet-asset", true, &asset),
            b: side("pybullet-pbdata", true, &description),
            asserted: true,
        },
    ];
    if fast_build {
        comparisons.push(Comparison {
            label: format!("gaitlab fast build vs pybullet, {ours}"),
            a: side("gaitlab-fast", false, &fast),
            b: side("pybullet-asset", true, &asset),
            asserted: false,
        });
    }
    comparisons
}

/// gaitlab's default profile (engine, import and ground at their
/// defaults, which are pybullet's) against plain pybullet, which sets only
/// what the paper's code sets: time step, solver iterations, gravity and the
/// two frictions. A default is tested here, not copied.
pub fn default_profile_comparison(profile: &SimSetup) -> Comparison {
    Comparison {
        label: "gaitlab vs plain pybullet, default profile (experiments/sim/pybullet.yaml)".into(),
        a: Side {
            label: "gaitlab-default".into(),
            engine: Engine::Gaitlab,
            setup: profile.clone(),
        },
        b: Side {
            label: "pybullet-default".into(),
            engine: Engine::Pybullet,
            setup: profile.clone(),
        },
        asserted: true,
    }
}

/// The sim-layer scenarios MetaGym can run: joint targets through
/// `LocomotionGymEnv.step` after its reset (COM at the start height).
pub fn metagym_scenarios(setup: &SimSetup, seed: u64) -> Vec<Scenario> {
    scenarios(setup, seed)
        .into_iter()
        .filter(|s| matches!(s.name, "stand" | "trot" | "random"))
        .collect()
}

/// gaitlab in each MetaGym world (settings files `metagym` and
/// `etgrl_train`) against MetaGym's real env in the same world.
pub fn metagym_comparisons(metagym: &SimSetup, etgrl_train: &SimSetup) -> Vec<Comparison> {
    let pair = |world: &str, file: &str, setup: &SimSetup| Comparison {
        label: format!("gaitlab ({file}) vs MetaGym's A1GymEnv, world {world}"),
        a: Side {
            label: format!("gaitlab-{world}"),
            engine: Engine::Gaitlab,
            setup: setup.clone(),
        },
        b: Side {
            label: format!("metagym-{world}"),
            engine: Engine::MetaGym(world.into()),
            setup: setup.clone(),
        },
        asserted: true,
    };
    vec![
        pair("default", "experiments/sim/metagym.yaml", metagym),
        pair(
            "etgrl_train",
            "experiments/sim/etgrl_train.yaml",
            etgrl_train,
        ),
    ]
}

/// The label of the MuJoCo comparisons (the report introduces them).
pub const MUJOCO_LABEL: &str = "gaitlab's MuJoCo world vs MuJoCo's Python bindings";

/// gaitlab's MuJoCo world against MuJoCo's own Python bindings, for each
/// robot's MuJoCo setup: the same MuJoCo (2.2.2, Debian's library on both
/// sides), so asserted bitwise.
pub fn mujoco_comparisons(setups: &[(&str, &SimSetup)]) -> Vec<Comparison> {
    setups
        .iter()
        .map(|(robot, setup)| Comparison {
            label: format!("{MUJOCO_LABEL}, {robot}"),
            a: Side {
                label: format!("gaitlab-mujoco-{robot}"),
                engine: Engine::Gaitlab,
                setup: (*setup).clone(),
            },
            b: Side {
                label: format!("mujoco-python-{robot}"),
                engine: Engine::MujocoPython,
                setup: (*setup).clone(),
            },
            asserted: true,
        })
        .collect()
}

/// Runs every comparison on every scenario, writing trajectories under `dir`.
pub fn run(
    comparisons: &[Comparison],
    scenarios: &[Scenario],
    dir: &Path,
    pybullet: &Pybullet,
) -> anyhow::Result<Vec<ComparisonResult>> {
    crate::io::create_dir(dir).map_err(|e| anyhow::anyhow!("{}: {e}", dir.display()))?;
    let mut cache: std::collections::HashMap<String, Trajectory> = Default::default();
    let progress = indicatif::ProgressBar::new((comparisons.len() * scenarios.len()) as u64);
    progress.set_style(
        indicatif::ProgressStyle::with_template("cross-check {bar:30} {pos}/{len} {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let mut results = Vec::new();
    for c in comparisons {
        let mut summaries = Vec::new();
        for s in scenarios {
            progress.set_message(format!("{} / {}", c.label, s.name));
            let mut load = |side: &Side| -> anyhow::Result<Trajectory> {
                let key = format!("{}_{}", side.label, s.name);
                if let Some(t) = cache.get(&key) {
                    return Ok(t.clone());
                }
                let t = Trajectory::read(&run_side(side, s, dir, pybullet)?)?;
                cache.insert(key, t.clone());
                Ok(t)
            };
            let ta = load(&c.a)?;
            let tb = load(&c.b)?;
            summaries.push(compare(s.name, &ta, &tb)?);
            progress.inc(1);
        }
        results.push(ComparisonResult {
            label: c.label.clone(),
            a: c.a.label.clone(),
            b: c.b.label.clone(),
            asserted: c.asserted,
            scenarios: summaries,
        });
    }
    progress.finish_and_clear();
    Ok(results)
}
