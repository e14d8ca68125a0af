//! Deterministic evaluation with the policy's mean action, each episode in a
//! fresh world: the held-out protocol (N perturbed starts from a seed stream
//! no training, ES or selection draws from; the same starts for every job of
//! an experiment, so arms are compared on common starts) and the nominal
//! start (a secondary, labelled metric, recorded step by step for the
//! tables and figures).
//!
//! Success is defined here and only here (`success`): the episode runs to
//! its time limit without any termination, at a mean forward speed of at
//! least `min_speed`. A seed succeeds when at least half of its held-out
//! starts succeed (`seed_succeeds`).

use super::error::{ExperimentError, Result};
use crate::robot::MOTORS;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::sync::Arc;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::env::{
    EndReason, EnvConfig, GaitEnv, RewardTerms, Start, StartNoise, TrajectoryGenerator, OBS_DIM,
};
use crate::gait::{FootSample, GaitAnalysis};
use crate::robot::Quadruped;

/// The evaluation protocol of an experiment (`evaluation:` in its file).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EvaluationConfig {
    /// Held-out starts per evaluation.
    pub episodes: usize,
    /// Seed of the held-out stream (`held_out_starts`).
    pub seed: u64,
    /// How far the held-out starts depart from the nominal one.
    pub start: StartNoise,
    /// Also evaluate the nominal start (secondary; Table 1 and the figures).
    pub nominal: bool,
    /// Mean forward speed a successful episode reaches, m/s.
    pub min_speed: f64,
}

impl Default for EvaluationConfig {
    fn default() -> Self {
        Self {
            episodes: 20,
            seed: 0,
            start: StartNoise::default(),
            nominal: true,
            min_speed: 0.5,
        }
    }
}

impl EvaluationConfig {
    pub fn check(&self) -> Result<()> {
        if self.episodes == 0 && !self.nominal {
            return Err(ExperimentError::Invalid(
                "evaluation: episodes is 0 and nominal is false: nothing to evaluate".into(),
            ));
        }
        if !(self.min_speed.is_finite()) {
            return Err(ExperimentError::Invalid(format!(
                "evaluation.min_speed must be finite, got {}",
                self.min_speed
            )));
        }
        self.start
            .check()
            .map_err(|e| ExperimentError::Invalid(format!("evaluation.{e}")))
    }
}

/// Seed-stream tags: the held-out starts and the ES's starts are drawn from
/// streams of their own, so neither ever sees the other's starts (training
/// resets draw from the environments' seeds, which carry neither tag).
const HELD_OUT_TAG: u64 = 0x4845_4C44_4F55_5453; // "HELDOUTS"
const ES_TAG: u64 = 0x4553_5354_4152_5453; // "ESSTARTS"

fn stream(tag: u64, seed: u64, index: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(tag ^ seed.wrapping_mul(0x9E37_79B9_7F4A_7C15));
    rng.set_stream(index);
    rng
}

/// The held-out starts: `n` draws of stream `seed`.
pub fn held_out_starts(noise: &StartNoise, n: usize, seed: u64) -> Vec<Start> {
    let mut rng = stream(HELD_OUT_TAG, seed, 0);
    (0..n).map(|_| Start::draw(noise, &mut rng)).collect()
}

/// The start of ES iteration `iteration` of the job seeded `seed`.
pub fn es_start(noise: &StartNoise, seed: u64, iteration: u64) -> Start {
    Start::draw(noise, &mut stream(ES_TAG, seed, iteration))
}

/// The one definition of success (see the module's documentation).
pub fn success(episode: &EvalSummary, min_speed: f64) -> bool {
    episode.end == "time_limit" && episode.speed >= min_speed
}

/// Trot success, the paper's outcome: success, and the episode's gait is a
/// trot (`crate::gait`). An episode recorded before gaits were (`gait`
/// absent) is not a trot success.
pub fn trot_success(episode: &EvalSummary, min_speed: f64) -> bool {
    success(episode, min_speed) && episode.gait.is_some_and(|g| g.is_trot())
}

/// A seed succeeds when at least half of its held-out starts do.
pub fn seed_succeeds(success_rate: f64) -> bool {
    success_rate >= 0.5
}

/// The name of an episode's end (`EndReason::name`; "none": not ended).
pub fn end_name(end: Option<EndReason>) -> &'static str {
    end.map_or("none", EndReason::name)
}

/// The held-out evaluation of one policy.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct HeldOutSummary {
    pub episodes: usize,
    pub seed: u64,
    pub success_rate: f64,
    pub mean_return: f64,
    pub mean_length: f64,
    pub mean_speed: f64,
    pub mean_distance: f64,
    /// Episodes per end reason (`EndReason::ALL`).
    pub end_reasons: BTreeMap<String, usize>,
    /// Share of the episodes that are trot successes (`trot_success`);
    /// absent in records made before gaits were classified.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trot_success_rate: Option<f64>,
    /// Episodes per gait (`Gait::name`; "none": too short to classify);
    /// empty in records made before gaits were classified.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub gaits: BTreeMap<String, usize>,
}

impl HeldOutSummary {
    pub fn of(episodes: &[EvalSummary], seed: u64, min_speed: f64) -> Self {
        let n = episodes.len().max(1) as f64;
        let mean = |f: &dyn Fn(&EvalSummary) -> f64| episodes.iter().map(f).sum::<f64>() / n;
        let mut end_reasons: BTreeMap<String, usize> = EndReason::ALL
            .iter()
            .map(|r| (r.name().to_string(), 0))
            .collect();
        for e in episodes {
            *end_reasons.entry(e.end.clone()).or_default() += 1;
        }
        let mut gaits: BTreeMap<String, usize> = BTreeMap::new();
        for e in episodes {
            let name = e.gait.map_or(NO_GAIT, |g| g.gait.name());
            *gaits.entry(name.to_string()).or_default() += 1;
        }
        Self {
            episodes: episodes.len(),
            seed,
            success_rate: mean(&|e| if success(e, min_speed) { 1.0 } else { 0.0 }),
            mean_return: mean(&|e| e.episode_return),
            mean_length: mean(&|e| e.length as f64),
            mean_speed: mean(&|e| e.speed),
            mean_distance: mean(&|e| e.distance),
            end_reasons,
            trot_success_rate: Some(mean(&|e| {
                if trot_success(e, min_speed) {
                    1.0
                } else {
                    0.0
                }
            })),
            gaits,
        }
    }
}

/// Summary of one evaluation episode.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct EvalSummary {
    pub episode_return: f64,
    pub length: usize,
    /// Ended by a termination (any rule), not the time limit.
    pub fell: bool,
    /// Why it ended (`EndReason::ALL`).
    #[serde(default)]
    pub end: String,
    pub distance: f64,
    pub speed: f64,
    pub roll_std: f64,
    pub roll_mean: f64,
    pub roll_max: f64,
    pub roll_min: f64,
    pub pitch_std: f64,
    pub pitch_mean: f64,
    pub pitch_max: f64,
    pub pitch_min: f64,
    /// Each reward term summed over the episode, before `reward.scale`
    /// (written to `final_terms.csv`; not kept in checkpoints).
    #[serde(skip)]
    pub terms: RewardTerms,
    /// The episode's gait from its foot contacts (`crate::gait::analyse`);
    /// `None` when too short to classify, or recorded before gaits were.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gait: Option<GaitAnalysis>,
}

/// The gait cell of an episode too short to classify.
pub const NO_GAIT: &str = "none";

/// One recorded step: time, base x y z, roll pitch yaw, body-frame roll and
/// pitch rates, and the four feet in the base frame (x, z).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EvalStep {
    pub t: f64,
    pub base: [f64; 3],
    pub rpy: [f64; 3],
    pub rates: [f64; 3],
    pub feet_body: [[f64; 3]; 4],
    /// The feet in the world frame, m.
    pub feet_world: [[f64; 3]; 4],
    /// Foot contacts (FR, FL, RR, RL) after the step.
    pub contacts: [bool; 4],
}

impl EvalStep {
    /// A step from world-frame readings: the base's position, rotation,
    /// roll-pitch-yaw and angular velocity, the feet and their contacts;
    /// the rates and feet in the base frame follow from the rotation.
    pub fn from_world(
        t: f64,
        base: [f64; 3],
        rotation: &nalgebra::UnitQuaternion<f64>,
        rpy: [f64; 3],
        angular_velocity: [f64; 3],
        feet_world: [[f64; 3]; 4],
        contacts: [bool; 4],
    ) -> Self {
        let inverse = rotation.inverse();
        let rates = inverse * nalgebra::Vector3::from(angular_velocity);
        let origin = nalgebra::Vector3::from(base);
        let feet_body = feet_world.map(|p| {
            let v = inverse * (nalgebra::Vector3::from(p) - origin);
            [v[0], v[1], v[2]]
        });
        Self {
            t,
            base,
            rpy,
            rates: [rates[0], rates[1], rates[2]],
            feet_body,
            feet_world,
            contacts,
        }
    }
}

fn stats(v: &[f64]) -> (f64, f64, f64, f64) {
    let n = v.len().max(1) as f64;
    let mean = v.iter().sum::<f64>() / n;
    let std = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n).sqrt();
    let max = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let min = v.iter().copied().fold(f64::INFINITY, f64::min);
    (std, mean, max, min)
}

/// A deterministic policy; an error (a network failure) ends the evaluation.
pub type EvalPolicy<'a> = &'a (dyn Fn(&[f64; OBS_DIM]) -> Result<[f64; MOTORS]> + Sync);

/// Runs the evaluation episode from the nominal start.
pub fn evaluate_policy(
    env_config: &EnvConfig,
    a1: &Arc<Quadruped>,
    generator: Option<Arc<dyn TrajectoryGenerator>>,
    policy: EvalPolicy,
) -> Result<(EvalSummary, Vec<EvalStep>)> {
    evaluate_from(env_config, a1, generator, policy, &Start::nominal())
}

/// The held-out episodes (one per start) and, when asked, the nominal one
/// with its step-by-step record.
pub struct Evaluation {
    pub episodes: Vec<EvalSummary>,
    pub summary: HeldOutSummary,
    pub nominal: Option<(EvalSummary, Vec<EvalStep>)>,
    /// The first held-out episode step by step (empty without held-out
    /// starts): the episode a footfall diagram shows.
    pub first_held_out: Vec<EvalStep>,
}

impl Evaluation {
    /// `footfalls_csv` of the first held-out episode (of the nominal one
    /// when the protocol has no held-out starts).
    pub fn footfalls_csv(&self) -> String {
        match (&self.first_held_out[..], &self.nominal) {
            ([], Some((_, steps))) => footfalls_csv(steps),
            (steps, _) => footfalls_csv(steps),
        }
    }
}

/// The protocol: `cfg.episodes` held-out starts of stream `cfg.seed`, and
/// the nominal start if `cfg.nominal`.
pub fn evaluate_protocol(
    cfg: &EvaluationConfig,
    env_config: &EnvConfig,
    a1: &Arc<Quadruped>,
    generator: Option<Arc<dyn TrajectoryGenerator>>,
    policy: EvalPolicy,
    threads: usize,
) -> Result<Evaluation> {
    let starts = held_out_starts(&cfg.start, cfg.episodes, cfg.seed);
    let mut first_held_out = Vec::new();
    let episodes: Vec<EvalSummary> = per_start(&starts, threads, |start| {
        evaluate_from(env_config, a1, generator.clone(), policy, start)
    })?
    .into_iter()
    .enumerate()
    .map(|(i, (summary, steps))| {
        if i == 0 {
            first_held_out = steps;
        }
        summary
    })
    .collect();
    let nominal = if cfg.nominal {
        Some(evaluate_from(
            env_config,
            a1,
            generator,
            policy,
            &Start::nominal(),
        )?)
    } else {
        None
    };
    Ok(Evaluation {
        summary: HeldOutSummary::of(&episodes, cfg.seed, cfg.min_speed),
        episodes,
        nominal,
        first_held_out,
    })
}

/// `episode` from every start, the starts split in order over `threads`
/// workers; each episode runs in a world of its own, so the results are the
/// same (and in the same order) whatever the count.
pub fn per_start<T: Send>(
    starts: &[Start],
    threads: usize,
    episode: impl Fn(&Start) -> Result<T> + Sync,
) -> Result<Vec<T>> {
    let per = starts.len().div_ceil(threads.max(1)).max(1);
    let episode = &episode;
    std::thread::scope(|scope| {
        let workers: Vec<_> = starts
            .chunks(per)
            .map(|chunk| {
                scope.spawn(move || chunk.iter().map(episode).collect::<Result<Vec<_>, _>>())
            })
            .collect();
        workers
            .into_iter()
            .map(|w| {
                w.join().unwrap_or_else(|_| {
                    Err(ExperimentError::Invalid(
                        "an evaluation worker panicked".into(),
                    ))
                })
            })
            .collect::<Result<Vec<Vec<T>>>>()
    })
    .map(|v| v.into_iter().flatten().collect())
}

/// One deterministic episode from `start` in a fresh world.
pub fn evaluate_from(
    env_config: &EnvConfig,
    a1: &Arc<Quadruped>,
    generator: Option<Arc<dyn TrajectoryGenerator>>,
    policy: EvalPolicy,
    start: &Start,
) -> Result<(EvalSummary, Vec<EvalStep>)> {
    let mut env = GaitEnv::new(env_config.clone(), a1.clone(), 0, 0)?;
    env.set_generator(generator);
    let mut obs = env.reset_from(start)?;
    let start_x = env.state().base.position[0];
    let mut steps = Vec::new();
    let (mut ret, mut fell) = (0.0, false);
    let mut terms = RewardTerms::default();
    let mut end = None;
    for _ in 0..env_config.episode_steps {
        let s = env.step(&policy(&obs)?)?;
        end = s.end;
        ret += s.reward;
        terms.add(&s.terms);
        obs = s.obs;
        let st = env.state();
        steps.push(EvalStep::from_world(
            st.time,
            st.base.position,
            &st.base_rotation(),
            st.rpy,
            st.base.angular_velocity,
            st.foot_position,
            st.foot_contact,
        ));
        if s.terminated {
            fell = true;
            break;
        }
        if s.truncated {
            break;
        }
    }
    let summary = summarise(
        &steps,
        start_x,
        ret,
        terms,
        end_name(end),
        fell,
        env_config.sim.control_dt(),
    );
    Ok((summary, steps))
}

/// An episode's summary from its steps: `start_x` the base's x at the
/// start, `episode_return` and `terms` its rewards, `end` the name of its
/// end, `fell` whether a termination ended it, `dt` the control step. The
/// one computation of distance, speed, posture and gait, for gaitlab's
/// episodes and for those another engine ran (`results::transfer`).
pub fn summarise(
    steps: &[EvalStep],
    start_x: f64,
    episode_return: f64,
    terms: RewardTerms,
    end: &str,
    fell: bool,
    dt: f64,
) -> EvalSummary {
    let roll: Vec<f64> = steps.iter().map(|s| s.rpy[0]).collect();
    let pitch: Vec<f64> = steps.iter().map(|s| s.rpy[1]).collect();
    let (roll_std, roll_mean, roll_max, roll_min) = stats(&roll);
    let (pitch_std, pitch_mean, pitch_max, pitch_min) = stats(&pitch);
    let distance = steps.last().map(|s| s.base[0]).unwrap_or(start_x) - start_x;
    let length = steps.len();
    let samples: Vec<FootSample> = steps
        .iter()
        .map(|s| FootSample {
            contacts: s.contacts,
            position: s.feet_world,
        })
        .collect();
    let gait = crate::gait::analyse(&samples, dt);
    EvalSummary {
        episode_return,
        length,
        fell,
        end: end.into(),
        distance,
        speed: distance / (length.max(1) as f64 * dt),
        roll_std,
        roll_mean,
        roll_max,
        roll_min,
        pitch_std,
        pitch_mean,
        pitch_max,
        pitch_min,
        terms,
        gait,
    }
}

pub const EPISODES_HEADER: &str = "start,return,length,end,success,distance,speed,roll_std,roll_mean,roll_max,roll_min,pitch_std,pitch_mean,pitch_max,pitch_min,trot_success,gait,frequency,regularity,phase_consistency,duty_FR,duty_FL,duty_RR,duty_RL,phase_FL,phase_RR,phase_RL,clearance_FR,clearance_FL,clearance_RR,clearance_RL,slip_FR,slip_FL,slip_RR,slip_RL,hind_drag";
/// The columns of `EPISODES_HEADER` written before episodes had gaits.
pub const EPISODES_COLUMNS_BEFORE_GAITS: usize = 15;

/// An episode's gait columns (`EPISODES_HEADER` from `gait` on): empty
/// cells for a missing value, `none` for an episode too short to classify.
fn gait_cells(g: Option<&GaitAnalysis>) -> String {
    let Some(g) = g else {
        // The gait columns: those after the old ones and trot_success.
        let columns = EPISODES_HEADER.split(',').count() - EPISODES_COLUMNS_BEFORE_GAITS - 1;
        return format!("{NO_GAIT}{}", ",".repeat(columns - 1));
    };
    let num = |x: f64| {
        if x.is_finite() {
            format!("{x:.4}")
        } else {
            String::new()
        }
    };
    let r = &g.rhythm;
    let mut cells = vec![
        g.gait.name().to_string(),
        num(r.frequency),
        num(r.regularity),
        num(r.phase_consistency),
    ];
    cells.extend(r.duty.iter().map(|&x| num(x)));
    cells.extend(r.phase[1..].iter().map(|&x| num(x)));
    cells.extend(g.feet.swing_clearance.iter().map(|&x| num(x)));
    cells.extend(g.feet.stance_slip.iter().map(|&x| num(x)));
    cells.push(g.hind_drag.to_string());
    cells.join(",")
}
/// Per-episode records of a held-out evaluation (start index first).
pub fn episodes_csv(episodes: &[EvalSummary], min_speed: f64) -> String {
    let mut out = format!("{EPISODES_HEADER}\n");
    for (i, e) in episodes.iter().enumerate() {
        let _ = writeln!(
            out,
            "{i},{:.6},{},{},{},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{},{}",
            e.episode_return,
            e.length,
            e.end,
            success(e, min_speed),
            e.distance,
            e.speed,
            e.roll_std,
            e.roll_mean,
            e.roll_max,
            e.roll_min,
            e.pitch_std,
            e.pitch_mean,
            e.pitch_max,
            e.pitch_min,
            trot_success(e, min_speed),
            gait_cells(e.gait.as_ref())
        );
    }
    out
}

/// Each held-out episode's reward terms (start index first), one column per
/// term of `env::reward::Term`.
pub fn terms_csv(episodes: &[EvalSummary]) -> String {
    let mut out = format!("{}\n", RewardTerms::csv_header());
    for (i, e) in episodes.iter().enumerate() {
        let cells: Vec<String> = e.terms.0.iter().map(|v| format!("{v:.6}")).collect();
        let _ = writeln!(out, "{i},{}", cells.join(","));
    }
    out
}

/// The footfalls of an episode: its time and each foot's contact (1 down,
/// 0 up), one row per control step (the footfall diagram's data).
pub fn footfalls_csv(steps: &[EvalStep]) -> String {
    let mut out = String::from("t,FR,FL,RR,RL\n");
    for s in steps {
        let c = s.contacts.map(u8::from);
        let _ = writeln!(out, "{:.6},{},{},{},{}", s.t, c[0], c[1], c[2], c[3]);
    }
    out
}

pub const TRAJECTORY_HEADER: &str =
    "t,x,y,z,roll,pitch,yaw,roll_rate,pitch_rate,yaw_rate,FR_x,FR_z,FL_x,FL_z,RR_x,RR_z,RL_x,RL_z";

pub fn trajectory_csv(steps: &[EvalStep]) -> String {
    let mut out = format!("{TRAJECTORY_HEADER}\n");
    for s in steps {
        let _ = write!(
            out,
            "{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6}",
            s.t,
            s.base[0],
            s.base[1],
            s.base[2],
            s.rpy[0],
            s.rpy[1],
            s.rpy[2],
            s.rates[0],
            s.rates[1],
            s.rates[2]
        );
        for f in &s.feet_body {
            let _ = write!(out, ",{:.6},{:.6}", f[0], f[2]);
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_episode_row_has_a_cell_per_column_with_and_without_a_gait() {
        let columns = EPISODES_HEADER.split(',').count();
        let dt = 0.026;
        // A trot (FR and RL together, FL and RR half a cycle later) and an
        // episode too short to classify.
        let samples: Vec<FootSample> = (0..600)
            .map(|k| {
                let down = (k / 5) % 2 == 0;
                let contacts = [down, !down, !down, down];
                FootSample {
                    contacts,
                    position: contacts.map(|c| [0.0, 0.0, if c { 0.02 } else { 0.08 }]),
                }
            })
            .collect();
        let gait = crate::gait::analyse(&samples, dt);
        assert!(gait.is_some_and(|g| g.is_trot()), "{gait:?}");
        let episodes = [
            EvalSummary {
                end: "time_limit".into(),
                speed: 0.6,
                gait,
                ..Default::default()
            },
            EvalSummary::default(),
        ];
        let csv = episodes_csv(&episodes, 0.5);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 3);
        for l in &lines {
            assert_eq!(l.split(',').count(), columns, "{l}");
        }
        let cell = |row: &str, name: &str| {
            let i = EPISODES_HEADER.split(',').position(|h| h == name).unwrap();
            row.split(',').nth(i).unwrap().to_string()
        };
        assert_eq!(cell(lines[1], "gait"), "trot");
        assert_eq!(cell(lines[1], "trot_success"), "true");
        assert_eq!(cell(lines[1], "phase_consistency"), "1.0000");
        assert_eq!(cell(lines[1], "hind_drag"), "false");
        assert_eq!(cell(lines[2], "gait"), NO_GAIT);
        assert_eq!(cell(lines[2], "hind_drag"), "");
    }

    #[test]
    fn held_out_starts_are_reproducible_and_not_the_es_starts() {
        let noise = StartNoise::default();
        let a = held_out_starts(&noise, 20, 0);
        assert_eq!(a, held_out_starts(&noise, 20, 0));
        assert_ne!(
            a,
            held_out_starts(&noise, 20, 1),
            "another seed, other starts"
        );
        // A longer draw extends the shorter one (the first N are common).
        assert_eq!(&held_out_starts(&noise, 30, 0)[..20], a.as_slice());
        for job_seed in 0..5 {
            for it in 0..50 {
                let s = es_start(&noise, job_seed, it);
                assert!(!a.contains(&s), "an ES start is a held-out start");
            }
        }
        for s in &a {
            assert!(
                s.yaw.abs() <= noise.yaw && s.joint_offsets.iter().all(|q| q.abs() <= noise.joint)
            );
            assert_eq!(s.base_velocity[2], 0.0, "no vertical velocity");
        }
    }

    #[test]
    fn success_is_the_time_limit_at_speed() {
        let ep = |end: &str, speed: f64| EvalSummary {
            end: end.into(),
            speed,
            ..Default::default()
        };
        assert!(success(&ep("time_limit", 0.6), 0.5));
        assert!(!success(&ep("time_limit", 0.4), 0.5));
        assert!(!success(&ep("heading", 0.9), 0.5), "any termination fails");
        assert!(!success(&ep("tilt", 0.9), 0.5));
        let s = HeldOutSummary::of(&[ep("time_limit", 0.6), ep("tilt", 0.2)], 0, 0.5);
        assert_eq!(s.success_rate, 0.5);
        assert_eq!(s.end_reasons["tilt"], 1);
        assert!(seed_succeeds(s.success_rate));
    }
}
