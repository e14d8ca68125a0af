//! The cross-check's Markdown report, JSON summary and divergence plot.

use std::fmt::Write as _;
use std::path::Path;

use super::engines::{self, EngineRow};
use super::env_layer::{EnvLayerSummary, SENSITIVITY, TOLERANCE};
use super::{ComparisonResult, MUJOCO_LABEL};
use crate::plot::{save_panels, Line, Panel};

fn sci(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else {
        format!("{v:.1e}")
    }
}

fn row_ref(r: &Option<super::env_layer::RowRef>) -> String {
    match r {
        Some(r) => format!(
            "row {} (episode {}, step {}): `{}` by {}",
            r.row,
            r.episode,
            r.step,
            r.column,
            sci(r.difference)
        ),
        None => "none".into(),
    }
}

/// The env-layer section (`--metagym`).
fn env_layer_section(md: &mut String, env: &[EnvLayerSummary]) {
    let _ = writeln!(
        md,
        "## Env layer: gaitlab's `etgrl` layer vs MetaGym's A1GymEnv with the ETG wrapper
"
    );
    let _ = writeln!(
        md,
        "The same policy actions (times train.py's act_bound 0.3) and ETG weights (`runs/etg_weights.json`, \
         gaitlab's fit of ETG-RL's prior key points) on both sides; train.py's sensors (normal=1), \
         Param_Dict's reward weights, vel_d 0.6, reward_p 1. Both sides reset when the env says done \
         or after the scenario's episode length; a row per reset and per step. Scenarios: `etg_gait`, \
         zero actions (the ETG alone) for 600 steps; `random_policy`, uniform actions in [-1, 1] \
         (train.py's warm-up) for 600 steps in episodes of at most 200. The joint targets cannot be \
         bitwise equal: MetaGym's ETG signal goes through numpy's own exp, arccos, arcsin and \
         arctan2 (which can differ from glibc's in the last bit) and OpenBLAS's dot (a different summation order), so the \
         targets differ by about 1e-15 rad, and contacts grow that. Tolerance on \
         observation, reward and done: {TOLERANCE:.0e}; a difference is explained by the state when \
         it is at most {SENSITIVITY:.0e} x the state difference (the observation's finite differences \
         and scaling amplify up to ~385) plus, for the orientation columns MetaGym reads in single \
         precision, a few float ulps.\n"
    );
    let _ = writeln!(
        md,
        "| world | scenario | rows (episodes) | rows within tolerance | first beyond tolerance | state diff then (m, rad) | target diff then (rad) | explained by the state | cause | reset/done desync | max obs diff | max reward diff | max done diff | max base pose diff | max joint diff |"
    );
    let _ = writeln!(
        md,
        "|---|---|---:|---:|---|---:|---:|---|---|---|---:|---:|---:|---:|---:|"
    );
    for e in env {
        let _ = writeln!(
            md,
            "| {} | {} | {} ({}) | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            e.world,
            e.scenario,
            e.rows,
            e.episodes,
            e.rows_within_tolerance,
            row_ref(&e.first_beyond_tolerance),
            sci(e.state_difference_then),
            sci(e.target_difference_then),
            if e.explained_by_state {
                "yes"
            } else {
                "**no**"
            },
            e.cause,
            row_ref(&e.desync),
            sci(e.max_observation),
            sci(e.max_reward),
            sci(e.max_done),
            sci(e.max_base_pose),
            sci(e.max_joints),
        );
    }
    let _ = writeln!(md);
}

/// What introduces the MuJoCo comparisons: which MuJoCo runs on each side.
fn mujoco_intro(md: &mut String, versions: &str) {
    let _ = writeln!(
        md,
        "## MuJoCo: gaitlab's MuJoCo world against MuJoCo's own Python bindings\n"
    );
    let _ = writeln!(
        md,
        "The reference is MuJoCo's official Python bindings (pip `mujoco`, built by \
         `tests/mujoco/install_bindings.sh` against Debian's libmujoco) running \
         `tests/mujoco/replay.py` on the MJCF gaitlab's MuJoCo world compiled (`runs/*.mjcf.xml`: the \
         robot from the same URDF and spec, Bullet's masses and inertias): the same start, the PD in \
         Python every substep through the model's motors, MuJoCo's own readouts (mj_kinematics, \
         mj_comPos, mj_comVel, mj_objectVelocity, mju_mat2Quat). Versions, as the bindings report \
         them: `{versions}`; gaitlab links Debian's libmujoco 2.2.2. Where both run the same \
         MuJoCo the trajectories must be bitwise equal.\n"
    );
}

/// One comparison's section: its sides and a row per scenario.
fn comparison_section(md: &mut String, r: &ComparisonResult) {
    let _ = writeln!(md, "## {}\n", r.label);
    let _ = writeln!(
        md,
        "`{}` (a) against `{}` (b){}.\n",
        r.a,
        r.b,
        if r.asserted {
            ""
        } else {
            "; reported, not asserted"
        }
    );
    let _ = writeln!(
        md,
        "| scenario | steps | first differing step | max diff, any column | position (m) | orientation (rad) | joints RMS (rad) | final height diff (m) | forward a (m) | forward b (m) | forward rel. diff | mean height a / b (m) | contacts agree |"
    );
    let _ = writeln!(
        md,
        "|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
    );
    for s in &r.scenarios {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {:.4} | {:.4} | {} | {:.4} / {:.4} | {:.1} % |",
            s.scenario,
            s.steps,
            match (&s.first_difference, &s.first_difference_column) {
                (Some(k), Some(c)) => format!("{k} (`{c}`)"),
                _ => "none (bitwise)".into(),
            },
            sci(s.max_difference),
            sci(s.max_position_error),
            sci(s.max_orientation_error),
            sci(s.max_joint_rms),
            sci(s.final_height_error),
            s.forward_a,
            s.forward_b,
            sci(s.forward_relative_error),
            s.mean_height_a,
            s.mean_height_b,
            100.0 * s.contact_agreement
        );
    }
    let _ = writeln!(md);
}

/// Writes `crosscheck.md`, `crosscheck.json`, `env_layer.json` (with
/// `--metagym`), `engines.json` (with `--mujoco`) and `divergence.{svg,png}`.
pub fn write_report(
    results: &[ComparisonResult],
    env: &[EnvLayerSummary],
    engine_rows: &[EngineRow],
    mujoco_versions: Option<&str>,
    dir: &Path,
    command: &str,
) -> anyhow::Result<()> {
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Cross-check: gaitlab against pybullet, MetaGym and MuJoCo\n"
    );
    let _ = writeln!(
        md,
        "Generated by `{command}`. Both sides read the same settings file (one per side and scenario, \
         in `runs/` beside this report), replay the same joint targets under the same PD (recomputed every \
         2 ms substep), and write the same CSV columns. A row per scenario; errors are the maximum \
         over the run. Position: |base COM position difference|; orientation: max |roll, pitch, yaw \
         difference|; joints: RMS over the 12 joint angles; forward: base x displacement of each side; \
         contacts: share of foot-contact flags that agree.\n"
    );
    let mut introduced = false;
    for r in results {
        if r.label.starts_with(MUJOCO_LABEL) && !introduced {
            mujoco_intro(&mut md, mujoco_versions.unwrap_or("not reported"));
            introduced = true;
        }
        comparison_section(&mut md, r);
    }
    if !env.is_empty() {
        env_layer_section(&mut md, env);
        let json = serde_json::to_string_pretty(env).map_err(anyhow::Error::msg)?;
        crate::io::write_atomic(&dir.join("env_layer.json"), json.as_bytes())
            .map_err(anyhow::Error::msg)?;
    }
    if !engine_rows.is_empty() {
        engines::section(&mut md, engine_rows);
        let json = serde_json::to_string_pretty(engine_rows).map_err(anyhow::Error::msg)?;
        crate::io::write_atomic(&dir.join("engines.json"), json.as_bytes())
            .map_err(anyhow::Error::msg)?;
    }
    let _ = writeln!(md, "![divergence over time](divergence.png)\n");
    let _ = writeln!(
        md,
        "Zero differences are plotted at 1e-16 (the plot's floor)."
    );
    crate::io::write_atomic(&dir.join("crosscheck.md"), md.as_bytes())
        .map_err(anyhow::Error::msg)?;
    let json = serde_json::to_string_pretty(results).map_err(anyhow::Error::msg)?;
    crate::io::write_atomic(&dir.join("crosscheck.json"), json.as_bytes())
        .map_err(anyhow::Error::msg)?;

    save_panels(&dir.join("divergence"), &divergence_panels(results), 2).map_err(anyhow::Error::msg)
}

/// The divergence figure: each comparison's base position error over time,
/// a line per scenario.
fn divergence_panels(results: &[ComparisonResult]) -> Vec<Panel> {
    results
        .iter()
        .map(|r| Panel {
            title: r.label.clone(),
            x_label: "time (s)".into(),
            y_label: "base position error (m)".into(),
            lines: r
                .scenarios
                .iter()
                .map(|s| Line {
                    label: s.scenario.clone(),
                    points: s
                        .divergence
                        .time
                        .iter()
                        .copied()
                        .zip(s.divergence.position.iter().copied())
                        .collect(),
                })
                .collect(),
            bands: vec![],
            band_note: None,
            log_y: true,
            floor: 1e-16,
        })
        .collect()
}
