//! The env-layer cross-check: gaitlab's `etgrl` layer against MetaGym's
//! A1GymEnv with the ETG wrapper on (`tests/metagym/metagym_env.py --layer
//! env`), driven by the same policy actions and ETG weights, resetting at
//! the same moments; observation, reward and done compared row by row.

use crate::robot::MOTORS;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Arc;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use super::{Pybullet, Trajectory};
use crate::env::{EnvConfig, EnvLayer, GaitEnv, Normalization, RewardKind, TrajectoryGenerator};
use crate::ftg::{CentreSpacing, FitMethod, Ftg, FtgConfig};
use crate::robot::SimSetup;

/// Agreement asked of observation, reward and done while the simulated
/// states agree.
pub const TOLERANCE: f64 = 1e-9;

/// How much an MDP column can amplify a state difference: the observation's
/// finite differences over 0.026 s, scaled by 1/0.1, give 1/(0.026 x 0.1)
/// ~ 385; the reward's velocities ~ 40. A difference beyond this bound
/// (plus the single-precision allowance below) is not the state's doing.
pub const SENSITIVITY: f64 = 1e3;

/// MetaGym reads the base orientation and its rates in single precision
/// (`robot/latency.rs`): a state difference far below a float's resolution
/// can still flip a rounding. Allowance, in float ulps of the value.
const SINGLE_PRECISION_ULPS: f64 = 4.0;

/// A sequence of policy actions and the episode length that resets.
#[derive(Debug, Clone)]
pub struct EnvScenario {
    pub name: &'static str,
    pub actions: Vec<[f64; MOTORS]>,
    pub episode_steps: usize,
}

/// ETG-RL's zero-action gait (the ETG alone, 600 steps) and its random
/// warm-up policy (uniform actions in [-1, 1], train.py's first 1e4 steps),
/// 3 episodes of at most 200 steps.
pub fn env_scenarios(seed: u64) -> Vec<EnvScenario> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let random = (0..600)
        .map(|_| std::array::from_fn(|_| rng.gen_range(-1.0..1.0)))
        .collect();
    vec![
        EnvScenario {
            name: "etg_gait",
            actions: vec![[0.0; 12]; 600],
            episode_steps: 600,
        },
        EnvScenario {
            name: "random_policy",
            actions: random,
            episode_steps: 200,
        },
    ]
}

/// ETG-RL's trajectory generator: its CPG phases and centre spacing, its
/// gradient-descent fit of the prior key points.
pub fn etgrl_ftg() -> Result<Ftg, crate::ftg::FtgError> {
    Ftg::fit(FtgConfig {
        centres: CentreSpacing::Etg,
        phase_offset: -std::f64::consts::FRAC_PI_2,
        fit: FitMethod::EtgDescent,
        ..FtgConfig::default()
    })
}

/// The env as A1GymEnv's defaults and train.py's sensors set it: the etgrl
/// layer, ETG scaling, the ETG reward at Param_Dict's weights (the paper's)
/// with A1GymEnv's vel_d 0.6 and reward_p 1, its stuck rule and heading limit.
pub fn etgrl_env_config(setup: &SimSetup, episode_steps: usize) -> EnvConfig {
    let mut cfg = EnvConfig {
        sim: setup.clone(),
        layer: EnvLayer::Etgrl,
        episode_steps,
        observation: Normalization::Etg,
        ..EnvConfig::default()
    };
    cfg.reward.kind = RewardKind::Etg;
    cfg.termination.stuck_window = 10;
    cfg.termination.max_abs_yaw = Some(0.6);
    cfg
}

/// The ETG weights as MetaGym's ETG wrapper loads them: w 3 x H (the y
/// row zero), b 3.
fn etg_weights_json(ftg: &Ftg) -> String {
    let zeros = vec![0.0; ftg.config.kernels];
    let w = [&ftg.weights[0], &zeros, &ftg.weights[1]];
    serde_json::json!({"w": w, "b": [ftg.bias[0], 0.0, ftg.bias[1]]}).to_string()
}

fn header() -> Vec<String> {
    let mut h: Vec<String> = ["episode", "step", "done", "reward"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    h.extend((0..49).map(|i| format!("o{i}")));
    h.extend(["x", "y", "z", "roll", "pitch", "yaw"].map(String::from));
    h.extend((0..12).map(|i| format!("q{i}")));
    h.extend((0..12).map(|i| format!("target{i}")));
    h
}

/// gaitlab's side: the rows metagym_env.py writes.
fn run_gaitlab(
    setup: &SimSetup,
    ftg: &Ftg,
    scenario: &EnvScenario,
    out: &Path,
) -> anyhow::Result<()> {
    let cfg = etgrl_env_config(setup, scenario.episode_steps);
    let mut env = GaitEnv::from_config(cfg, 0).map_err(anyhow::Error::msg)?;
    let generator: Arc<dyn TrajectoryGenerator> = Arc::new(ftg.clone());
    env.set_generator(Some(generator));
    let mut rows = vec![header().join(",")];
    let mut emit = |env: &GaitEnv,
                    episode: usize,
                    step: usize,
                    done: bool,
                    reward: f64,
                    targets: [f64; MOTORS]| {
        let s = env.state();
        let mut v = vec![
            episode as f64,
            step as f64,
            if done { 1.0 } else { 0.0 },
            reward,
        ];
        v.extend(env.observation());
        v.extend(s.base.position);
        v.extend(s.rpy);
        v.extend(s.q);
        v.extend(targets);
        rows.push(
            v.iter()
                .map(|x| format!("{x:.17e}"))
                .collect::<Vec<_>>()
                .join(","),
        );
    };
    let (mut episode, mut step) = (0, 0);
    let none = [f64::NAN; 12];
    env.reset().map_err(anyhow::Error::msg)?;
    emit(&env, episode, step, false, 0.0, none);
    for a in &scenario.actions {
        let targets = env.targets(a);
        let r = env.step(a).map_err(anyhow::Error::msg)?;
        step += 1;
        emit(&env, episode, step, r.terminated, r.reward, targets);
        if r.terminated || r.truncated {
            (episode, step) = (episode + 1, 0);
            env.reset().map_err(anyhow::Error::msg)?;
            emit(&env, episode, step, false, 0.0, none);
        }
    }
    crate::io::write_user_path(out, (rows.join("\n") + "\n").as_bytes())
        .map_err(|e| anyhow::anyhow!("{}: {e}", out.display()))
}

/// A place in the two row sequences.
#[derive(Debug, Clone, Serialize)]
pub struct RowRef {
    /// Row index (0: the first reset).
    pub row: usize,
    pub episode: usize,
    pub step: usize,
    pub column: String,
    pub difference: f64,
}

/// One scenario in one world.
#[derive(Debug, Clone, Serialize)]
pub struct EnvLayerSummary {
    pub world: String,
    pub scenario: String,
    /// Rows compared (resets included); fewer than either side's when the
    /// two stop resetting together.
    pub rows: usize,
    pub episodes: usize,
    /// First row where the two sides' episodes or steps differ (a done on
    /// one side only).
    pub desync: Option<RowRef>,
    /// First row where any column differs at all.
    pub first_difference: Option<RowRef>,
    /// First row where observation, reward or done differ by more than
    /// `TOLERANCE`.
    pub first_beyond_tolerance: Option<RowRef>,
    /// Largest difference in the base pose or joint angles at or before
    /// that row: whether the states had already drifted apart.
    pub state_difference_then: f64,
    /// Largest joint-target difference at or before that row (the ETG
    /// signal's round-off: numpy's own exp, arccos, arcsin, arctan2 and
    /// OpenBLAS's dot against glibc's and a plain sum).
    pub target_difference_then: f64,
    /// Why it differs: the states' chaos, or the MDP itself.
    pub cause: String,
    /// Whether the difference is within what the state difference explains
    /// (`SENSITIVITY`, single-precision readings); false names a defect.
    pub explained_by_state: bool,
    pub max_observation: f64,
    pub max_reward: f64,
    pub max_done: f64,
    pub max_base_pose: f64,
    pub max_joints: f64,
    /// The steps that agree to `TOLERANCE` from the start.
    pub rows_within_tolerance: usize,
}

fn compare(
    world: &str,
    scenario: &str,
    a: &Trajectory,
    b: &Trajectory,
) -> anyhow::Result<EnvLayerSummary> {
    if a.header != b.header {
        return Err(anyhow::anyhow!(
            "{world}/{scenario}: the two sides have different columns"
        ));
    }
    let col = |name: &str| a.col(name);
    let (obs0, x0, q0, t0) = (col("o0")?, col("x")?, col("q0")?, col("target0")?);
    let single_precision = (obs0 + 7)..(obs0 + 13);
    let (reward_col, done_col) = (col("reward")?, col("done")?);
    let group = |k: usize| -> usize {
        match k {
            _ if k == done_col => 2,
            _ if k == reward_col => 1,
            _ if (obs0..obs0 + 49).contains(&k) => 0,
            _ if (x0..x0 + 6).contains(&k) => 3,
            _ if (q0..q0 + 12).contains(&k) => 4,
            _ if (t0..t0 + 12).contains(&k) => 5,
            _ => 6,
        }
    };
    let mut s = EnvLayerSummary::empty(world, scenario);
    let (mut state_so_far, mut target_so_far) = (0.0f64, 0.0f64);
    for (i, (ra, rb)) in a.rows.iter().zip(&b.rows).enumerate() {
        let place = |column: usize, difference: f64| RowRef {
            row: i,
            episode: ra[0] as usize,
            step: ra[1] as usize,
            column: a.header[column].clone(),
            difference,
        };
        if ra[0] != rb[0] || ra[1] != rb[1] {
            s.desync = Some(place(1, (ra[1] - rb[1]).abs()));
            break;
        }
        s.rows = i + 1;
        s.episodes = ra[0] as usize + 1;
        let worst = worst_by_group(ra, rb, &group);
        let any = largest(&worst[..6]);
        if s.first_difference.is_none() && any.1 > 0.0 {
            s.first_difference = Some(place(any.0, any.1));
        }
        state_so_far = state_so_far.max(worst[3].1).max(worst[4].1);
        target_so_far = target_so_far.max(worst[5].1);
        s.max_observation = s.max_observation.max(worst[0].1);
        s.max_reward = s.max_reward.max(worst[1].1);
        s.max_done = s.max_done.max(worst[2].1);
        s.max_base_pose = s.max_base_pose.max(worst[3].1);
        s.max_joints = s.max_joints.max(worst[4].1);
        let mdp = largest(&worst[..3]);
        if s.first_beyond_tolerance.is_none() {
            if mdp.1 > TOLERANCE {
                s.first_beyond_tolerance = Some(place(mdp.0, mdp.1));
                let allowance = if single_precision.contains(&mdp.0) {
                    let value = ra[mdp.0].abs().max(rb[mdp.0].abs());
                    SINGLE_PRECISION_ULPS * f64::from(f32::EPSILON) * value
                } else {
                    0.0
                };
                s.explain(
                    &a.header[mdp.0],
                    mdp.1,
                    state_so_far,
                    target_so_far,
                    allowance,
                );
            } else {
                s.rows_within_tolerance = i + 1;
            }
        }
    }
    Ok(s)
}

/// The largest difference of each column group (observation, reward, done,
/// base pose, joints, targets, the rest) between two rows, and its column.
fn worst_by_group(ra: &[f64], rb: &[f64], group: &dyn Fn(usize) -> usize) -> [(usize, f64); 7] {
    let mut worst = [(0usize, 0.0f64); 7];
    for (k, (&u, &v)) in ra.iter().zip(rb).enumerate() {
        let d = super::column_difference(u, v);
        let g = group(k);
        if d > worst[g].1 {
            worst[g] = (k, d);
        }
    }
    worst
}

/// The (column, difference) with the largest difference.
fn largest(worst: &[(usize, f64)]) -> (usize, f64) {
    worst
        .iter()
        .copied()
        .fold((0, 0.0), |m, w| if w.1 > m.1 { w } else { m })
}

impl EnvLayerSummary {
    /// A summary before any row is read: every row agrees so far.
    fn empty(world: &str, scenario: &str) -> Self {
        Self {
            world: world.into(),
            scenario: scenario.into(),
            rows: 0,
            episodes: 0,
            desync: None,
            first_difference: None,
            first_beyond_tolerance: None,
            state_difference_then: 0.0,
            target_difference_then: 0.0,
            explained_by_state: true,
            cause: "none: every row agrees to the tolerance".into(),
            max_observation: 0.0,
            max_reward: 0.0,
            max_done: 0.0,
            max_base_pose: 0.0,
            max_joints: 0.0,
            rows_within_tolerance: 0,
        }
    }

    /// The first row beyond the tolerance, `column` off by `difference`:
    /// explained by the state when within `SENSITIVITY` times the state
    /// difference so far (plus `allowance` for a single-precision column).
    fn explain(
        &mut self,
        column: &str,
        difference: f64,
        state_so_far: f64,
        target_so_far: f64,
        allowance: f64,
    ) {
        self.state_difference_then = state_so_far;
        self.target_difference_then = target_so_far;
        self.explained_by_state = difference <= SENSITIVITY * state_so_far + allowance;
        self.cause = if self.explained_by_state {
            format!(
                "chaos: `{column}` differs by {:.1e} where the states differ by {state_so_far:.1e}, \
                 grown through contacts from joint targets {target_so_far:.1e} apart (the ETG \
                 signal's round-off in numpy and OpenBLAS){}",
                difference,
                if allowance > 0.0 {
                    "; MetaGym reads this column in single precision"
                } else {
                    ""
                }
            )
        } else {
            format!(
                "the MDP itself: `{column}` differs by {:.1e} while the states differ by only \
                 {state_so_far:.1e}",
                difference
            )
        };
    }
}

impl Pybullet {
    fn metagym_env(
        &self,
        world: &str,
        actions: &Path,
        etg: &Path,
        episode_steps: usize,
        out: &Path,
    ) -> anyhow::Result<()> {
        let mut cmd = Command::new(&self.python);
        cmd.arg(&self.metagym_script)
            .args(["--layer", "env", "--world", world, "--actions"])
            .arg(actions)
            .arg("--etg")
            .arg(etg)
            .args(["--episode-steps", &episode_steps.to_string(), "--out"])
            .arg(out);
        let what = "MetaGym env-layer run (`bash .ci/setup` installs metagym)";
        self.run(cmd, what, &self.metagym_script)
    }
}

/// Runs both worlds (MetaGym's `default` with `metagym`, its `etgrl_train`
/// with `etgrl_train`) on every scenario; files under `dir`.
pub fn run(
    worlds: &[(&str, SimSetup)],
    scenarios: &[EnvScenario],
    dir: &Path,
    pybullet: &Pybullet,
) -> anyhow::Result<Vec<EnvLayerSummary>> {
    crate::io::create_dir(dir).map_err(|e| anyhow::anyhow!("{}: {e}", dir.display()))?;
    let ftg = etgrl_ftg().map_err(anyhow::Error::msg)?;
    let etg: PathBuf = dir.join("etg_weights.json");
    crate::io::write_atomic(&etg, etg_weights_json(&ftg).as_bytes())
        .map_err(|e| anyhow::anyhow!("{}: {e}", etg.display()))?;
    let mut out = Vec::new();
    for s in scenarios {
        let actions = dir.join(format!("{}.actions.csv", s.name));
        crate::robot::scenario::write_targets_csv(&actions, &s.actions)
            .map_err(|e| anyhow::anyhow!("{}: {e}", actions.display()))?;
        for (world, setup) in worlds {
            let ours = dir.join(format!("env-gaitlab-{world}_{}.csv", s.name));
            let theirs = dir.join(format!("env-metagym-{world}_{}.csv", s.name));
            run_gaitlab(setup, &ftg, s, &ours)?;
            pybullet.metagym_env(world, &actions, &etg, s.episode_steps, &theirs)?;
            out.push(compare(
                world,
                s.name,
                &Trajectory::read(&ours)?,
                &Trajectory::read(&theirs)?,
            )?);
        }
    }
    Ok(out)
}
