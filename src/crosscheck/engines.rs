//! The two engines side by side, open loop: the same robot, PD and joint
//! targets in gaitlab's Bullet world (MetaGym's) and in its MuJoCo world,
//! summarised as a roboticist reads them: the stand height, how a drop
//! settles, how far the FTG's open-loop trot goes, and the trot's contact
//! timing (the gait classifier of `gaitlab::gait`).

use std::fmt::Write as _;

use serde::Serialize;

use super::{Comparison, Engine, Side, Trajectory};
use crate::gait::{analyse, FootSample, Gait, FEET};
use crate::robot::SimSetup;

/// A drop has settled once the base height stays within this of its final
/// value, m.
pub const SETTLE_BAND: f64 = 0.005;
/// The stand height is the mean over this last stretch of the stand, s.
pub const STAND_WINDOW_S: f64 = 1.0;

/// One engine's open-loop figures for one robot.
#[derive(Debug, Clone, Serialize)]
pub struct EngineFigures {
    pub engine: String,
    /// Mean base COM height over the stand's last second, m.
    pub stand_height: f64,
    /// Final base COM height after the drop from 0.4 m, m.
    pub drop_final_height: f64,
    /// Time after which the drop's base height stays within `SETTLE_BAND`
    /// of its final value, s.
    pub drop_settle_time: f64,
    /// Forward (x) displacement of the base over the open-loop trot, m.
    pub trot_distance: f64,
    /// The trot's gait label, stepping frequency (Hz), duty factor per
    /// foot and phase of each foot's touchdown in the cycle (FR, FL, RR,
    /// RL), after the classifier's settling second.
    pub trot_gait: Option<Gait>,
    pub trot_frequency: f64,
    pub trot_duty: [f64; 4],
    pub trot_phase: [f64; 4],
}

/// One robot in both engines.
#[derive(Debug, Clone, Serialize)]
pub struct EngineRow {
    pub robot: String,
    pub bullet: EngineFigures,
    pub mujoco: EngineFigures,
    /// The stand height in each engine as the ground friction and
    /// MuJoCo's friction cone change (`stand_variants`): the diagnosis of
    /// the stand-height difference, not a fit.
    pub stand_variants: Vec<StandVariant>,
}

/// The stand height of one world variant.
#[derive(Debug, Clone, Serialize)]
pub struct StandVariant {
    pub engine: String,
    pub cone: String,
    pub ground_friction: f64,
    pub stand_height: f64,
}

/// The stand (the cross-check's, 2 s toward the standing pose) in Bullet
/// and MuJoCo at ground friction 5 (MetaGym's) and 1, and in MuJoCo with
/// the elliptic cone as well: which setting the stand height follows.
pub fn stand_variants(bullet: &SimSetup, mujoco: &SimSetup) -> anyhow::Result<Vec<StandVariant>> {
    use crate::robot::run::run_drive;
    use crate::robot::scenario::{stand, Drive};
    use crate::sim::mujoco::Cone;
    let dt = bullet.control_dt();
    let steps = (2.0 / dt).round() as usize;
    let window = ((STAND_WINDOW_S / dt).round() as usize).clamp(1, steps);
    let mut out = Vec::new();
    for friction in [5.0, 1.0] {
        let mut variants = vec![("bullet", "pyramid", bullet.clone())];
        for cone in [Cone::Pyramidal, Cone::Elliptic] {
            let mut m = mujoco.clone();
            if let Some(s) = m.mujoco.as_mut() {
                s.cone = cone;
            }
            let name = if cone == Cone::Pyramidal {
                "pyramidal"
            } else {
                "elliptic"
            };
            variants.push(("mujoco", name, m));
        }
        for (engine, cone, mut setup) in variants {
            setup.ground.lateral_friction = friction;
            let mut sim =
                crate::robot::QuadrupedSim::from_setup(&setup).map_err(anyhow::Error::msg)?;
            let drive = Drive::Targets(stand(&setup.initial_pose, steps));
            let states = run_drive(&mut sim, &drive).map_err(anyhow::Error::msg)?;
            let tail = &states[states.len() - window..];
            out.push(StandVariant {
                engine: engine.into(),
                cone: cone.into(),
                ground_friction: friction,
                stand_height: tail.iter().map(|s| s.base.position[2]).sum::<f64>() / window as f64,
            });
        }
    }
    Ok(out)
}

/// The comparison (reported, not asserted) that runs both engines' worlds
/// through gaitlab on the cross-check's scenarios.
pub fn comparison(robot: &str, bullet: &SimSetup, mujoco: &SimSetup) -> Comparison {
    let side = |engine: &str, setup: &SimSetup| Side {
        label: format!("gaitlab-{engine}-{robot}"),
        engine: Engine::Gaitlab,
        setup: setup.clone(),
    };
    Comparison {
        label: format!("Bullet (MetaGym's world) vs MuJoCo, both through gaitlab, {robot}"),
        a: side("bullet", bullet),
        b: side("mujoco", mujoco),
        asserted: false,
    }
}

/// The figures of one side's trajectories (`stand`, `drop`, `trot`) at
/// control step `dt`.
pub fn figures(
    engine: &str,
    stand: &Trajectory,
    drop: &Trajectory,
    trot: &Trajectory,
    dt: f64,
) -> anyhow::Result<EngineFigures> {
    let z = |t: &Trajectory| -> anyhow::Result<Vec<f64>> {
        let c = t.col("z")?;
        Ok(t.rows.iter().map(|r| r[c]).collect())
    };
    let stand_z = z(stand)?;
    let window = ((STAND_WINDOW_S / dt).round() as usize).clamp(1, stand_z.len().max(1));
    let tail = &stand_z[stand_z.len().saturating_sub(window)..];
    let stand_height = tail.iter().sum::<f64>() / tail.len().max(1) as f64;
    let drop_z = z(drop)?;
    let drop_final_height = drop_z.last().copied().unwrap_or(f64::NAN);
    let unsettled = drop_z
        .iter()
        .rposition(|h| (h - drop_final_height).abs() > SETTLE_BAND)
        .map_or(0, |i| i + 1);
    let x = trot.col("x")?;
    let trot_distance = match (trot.rows.first(), trot.rows.last()) {
        (Some(a), Some(b)) => b[x] - a[x],
        _ => f64::NAN,
    };
    let contact_cols = FEET
        .iter()
        .map(|f| trot.col(&format!("c_{f}")))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let foot_cols = FEET
        .iter()
        .map(|f| {
            ["x", "y", "z"]
                .iter()
                .map(|a| trot.col(&format!("foot_{f}_{a}")))
                .collect::<anyhow::Result<Vec<_>>>()
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    let samples: Vec<FootSample> = trot
        .rows
        .iter()
        .map(|r| FootSample {
            contacts: std::array::from_fn(|f| r[contact_cols[f]] > 0.5),
            position: std::array::from_fn(|f| std::array::from_fn(|a| r[foot_cols[f][a]])),
        })
        .collect();
    let gait = analyse(&samples, dt);
    Ok(EngineFigures {
        engine: engine.into(),
        stand_height,
        drop_final_height,
        drop_settle_time: unsettled as f64 * dt,
        trot_distance,
        trot_gait: gait.map(|g| g.gait),
        trot_frequency: gait.map_or(f64::NAN, |g| g.rhythm.frequency),
        trot_duty: gait.map_or([f64::NAN; 4], |g| g.rhythm.duty),
        trot_phase: gait.map_or([f64::NAN; 4], |g| g.rhythm.phase),
    })
}

fn four(v: &[f64; 4], digits: usize) -> String {
    v.iter()
        .map(|x| {
            if x.is_finite() {
                format!("{x:.digits$}")
            } else {
                "-".into()
            }
        })
        .collect::<Vec<_>>()
        .join(" / ")
}

/// The report's section.
pub fn section(md: &mut String, rows: &[EngineRow]) {
    let _ = writeln!(
        md,
        "## The engines side by side, open loop: Bullet (MetaGym's world) and MuJoCo\n"
    );
    let _ = writeln!(
        md,
        "The same URDF, robot spec, PD (every 2 ms substep, 13 substeps a control step) and joint targets; \
         `experiments/sim/metagym.yaml` against `experiments/sim/mujoco.yaml` (the same world, MuJoCo's \
         engine at its defaults but for Bullet's friction product), both through gaitlab. Stand height: \
         mean base COM height over the stand's last {STAND_WINDOW_S} s. Drop: from 0.4 m under the PD toward \
         the standing pose; settled once the height stays within {:.0} mm of its final value. Trot: the \
         open-loop diagonal trot of joint targets (`gaitlab sim --scenario trot`, 5 s); its contact timing \
         from the foot contacts after the gait classifier's first second: gait, stepping frequency, duty \
         factor and touchdown phase per foot (FR / FL / RR / RL; a trot has FR with RL and FL with RR, half \
         a cycle apart). Why they differ is said below the tables.\n",
        SETTLE_BAND * 1e3
    );
    let _ = writeln!(
        md,
        "| robot | engine | stand height (m) | drop: final height (m) | drop: settled after (s) | trot distance (m) | trot gait | frequency (Hz) | duty FR / FL / RR / RL | phase FR / FL / RR / RL |"
    );
    let _ = writeln!(md, "|---|---|---:|---:|---:|---:|---|---:|---|---|");
    for r in rows {
        for f in [&r.bullet, &r.mujoco] {
            let _ = writeln!(
                md,
                "| {} | {} | {:.4} | {:.4} | {:.3} | {:.3} | {} | {:.2} | {} | {} |",
                r.robot,
                f.engine,
                f.stand_height,
                f.drop_final_height,
                f.drop_settle_time,
                f.trot_distance,
                f.trot_gait.map_or("not scored", |g| g.name()),
                f.trot_frequency,
                four(&f.trot_duty, 2),
                four(&f.trot_phase, 2),
            );
        }
    }
    let _ = writeln!(md);
    let _ = writeln!(
        md,
        "The stand height as the ground friction and MuJoCo's friction cone change (the stand above, \
         only those settings changed):\n"
    );
    let _ = writeln!(
        md,
        "| robot | engine | friction cone | ground friction | stand height (m) |"
    );
    let _ = writeln!(md, "|---|---|---|---:|---:|");
    for r in rows {
        for v in &r.stand_variants {
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {:.4} |",
                r.robot, v.engine, v.cone, v.ground_friction, v.stand_height
            );
        }
    }
    let _ = writeln!(md);
    let _ = writeln!(md, "{WHY}\n");
}

/// Why the engines differ, as the figures above show it (tests/crosscheck.rs
/// holds each statement against the figures).
const WHY: &str = "Why they differ. (1) Soft contacts: MuJoCo's contacts are soft by design \
(solref 0.02 s, solimp 0.9-0.95 over 1 mm, its defaults), Bullet's are rigid with position correction; \
with the elliptic cone, or at ground friction 1, MuJoCo stands a few millimetres lower than Bullet, the \
feet sunk into the ground. (2) The friction model: Bullet's stand height does not move with the ground \
friction, MuJoCo's pyramidal cone does. MuJoCo regularises a pyramidal contact's rows in proportion to \
the friction coefficient squared (its constraint model), so at MetaGym's ground friction 5 (times the \
foot's 1) the contact is much softer than at friction 1, and the robot sinks centimetres, not \
millimetres; at friction 1 the two cones agree. `experiments/sim/mujoco.yaml` keeps the pyramidal cone \
because it is what MetaGym's pyramid means (`enableConeFriction=0`), not because it agrees: the second \
engine is a test, not a fit. (3) What follows: in MuJoCo the feet stay down longer in the open-loop trot \
(a larger duty factor), the drop settles more slowly, and the trot covers a little less ground; the \
diagonal pairs still step together, half a cycle apart, in both. (4) The solvers (Bullet's 23 sequential \
impulse sweeps, MuJoCo's Newton to 1e-8) differ too; nothing here separates their share: not tested.";
