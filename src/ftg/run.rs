//! `gaitlab ftg`: the ES alone on the FTG with zero residual; writes the best
//! generator (YAML), the per-iteration log (CSV) and the foot trajectories.

use std::fmt::Write as _;
use std::path::Path;
use std::sync::Arc;

use super::es::{evaluate, zero_policy, Es, EsConfig, Evaluation};
use super::FtgError;
use super::{Ftg, FtgConfig};
use crate::env::EnvConfig;
use crate::env::Start;
use crate::plot::{save_panels, Line, Panel};
use crate::robot::Quadruped;

/// The four feet over one period in the body xOz plane (URDF base frame).
pub fn foot_trajectory_panels(ftgs: &[(&str, &Ftg)], robot: &Quadruped) -> Vec<Panel> {
    ["FR", "FL", "RR", "RL"]
        .iter()
        .enumerate()
        .map(|(leg, name)| Panel {
            title: format!("{name} foot, body xOz"),
            x_label: "x (m)".into(),
            y_label: "z (m)".into(),
            lines: ftgs
                .iter()
                .map(|(label, ftg)| Line {
                    label: label.to_string(),
                    points: (0..=100)
                        .map(|k| {
                            let t = ftg.config.period * k as f64 / 100.0;
                            let p = ftg.output(t, robot).foot_targets[leg];
                            (p[0], p[2])
                        })
                        .collect(),
                })
                .collect(),
            bands: vec![],
            band_note: None,
            log_y: false,
            floor: 0.0,
        })
        .collect()
}

fn speed(e: &Evaluation, dt: f64) -> f64 {
    e.distance / (e.steps as f64 * dt)
}

/// Runs the ES; returns a one-paragraph summary of before and after.
pub fn run_ftg_es(
    env: &EnvConfig,
    ftg_cfg: FtgConfig,
    es_cfg: EsConfig,
    iterations: usize,
    seed: u64,
    out: &Path,
) -> Result<String, FtgError> {
    let a1 = Arc::new(Quadruped::load(&env.sim)?);
    let base = Ftg::fit(ftg_cfg)?;
    let mut es = Es::new(es_cfg.clone(), base.config.key_points.len(), seed);
    let bar = indicatif::ProgressBar::new(iterations as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "ES {bar:30} {pos}/{len} {msg} [{elapsed_precise} < {eta}]",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let mut csv =
        String::from("iteration,current,best_sample,mean_sample,sigma,adopted,env_steps\n");
    let mut current = base.clone();
    for _ in 0..iterations {
        let (ftg, it, _) = es.iterate(&base, env, &a1, &zero_policy, &[Start::nominal()])?;
        current = ftg;
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{}",
            it.iteration,
            it.current,
            it.best_sample,
            it.mean_sample,
            it.sigma,
            it.adopted,
            it.env_steps
        );
        bar.set_message(format!(
            "current {:.1} best sample {:.1}",
            it.current, it.best_sample
        ));
        bar.inc(1);
    }
    bar.finish_and_clear();
    let written = |path: &Path, e: std::io::Error| FtgError::Write {
        path: path.to_path_buf(),
        detail: e.to_string(),
    };
    crate::io::create_dir(out).map_err(|e| written(out, e))?;
    let yaml = out.join("ftg.yaml");
    crate::io::write_atomic(&yaml, current.to_yaml()?.as_bytes()).map_err(|e| written(&yaml, e))?;
    let es_csv = out.join("es.csv");
    crate::io::write_atomic(&es_csv, csv.as_bytes()).map_err(|e| written(&es_csv, e))?;
    save_panels(
        &out.join("foot_trajectories"),
        &foot_trajectory_panels(&[("default", &base), ("after ES", &current)], &a1),
        2,
    )?;
    let dt = env.sim.control_dt();
    let steps = env.episode_steps;
    let before = evaluate(env, &a1, &base, &zero_policy, steps)?;
    let after = evaluate(env, &a1, &current, &zero_policy, steps)?;
    let summary = format!(
        "FTG only, {steps}-step episode: default return {:.2}, {} steps, {:.3} m/s{}; after {iterations} ES iterations ({} env steps): return {:.2}, {} steps, {:.3} m/s{}",
        before.episode_return,
        before.steps,
        speed(&before, dt),
        if before.fell { " (ended early)" } else { "" },
        es.env_steps,
        after.episode_return,
        after.steps,
        speed(&after, dt),
        if after.fell { " (ended early)" } else { "" },
    );
    let path = out.join("summary.txt");
    crate::io::write_atomic(&path, format!("{summary}\n").as_bytes())
        .map_err(|e| written(&path, e))?;
    Ok(summary)
}
