//! The foot trajectory generator and its evolution strategy.

use std::sync::Arc;

use gaitlab::env::EnvConfig;
use gaitlab::ftg::es::{evaluate, zero_policy, Es, EsConfig};
use gaitlab::ftg::{Ftg, FtgConfig};
use gaitlab::robot::{Quadruped, SimSetup};

fn a1() -> Arc<Quadruped> {
    Arc::new(Quadruped::load(&SimSetup::default()).unwrap())
}

#[test]
fn the_fit_reproduces_the_key_points() {
    let cfg = FtgConfig::default();
    assert!(cfg.kernels >= cfg.key_points.len());
    let ftg = Ftg::fit(cfg.clone()).unwrap();
    for (p, &t) in cfg.key_points.iter().zip(&cfg.key_times) {
        let o = ftg.offset(t);
        assert!(
            (o[0] - p[0]).abs() < 1e-6 && (o[1] - p[1]).abs() < 1e-6,
            "t {t}: {o:?} vs {p:?}"
        );
    }
}

#[test]
fn the_default_ftg_walks_forward_open_loop() {
    // Open loop, the default FTG's heading drifts past the 0.6 rad episode
    // limit, so this check lifts the yaw limit and keeps the physical fall
    // rules (tilt, base too low, foot above the base). In gaitlab's first
    // world (gaitlab_v1: box ground, cone friction, gravity -9.81) it walks
    // all 600 steps; in MetaGym's world (the default) it walks forward and
    // falls, as ETG-RL's open-loop trajectory does in MetaGym's real env.
    let ftg = Ftg::fit(FtgConfig::default()).unwrap();
    let run = |sim: gaitlab::robot::SimSetup| {
        let mut env = EnvConfig {
            sim,
            ..EnvConfig::default()
        };
        env.termination.max_abs_yaw = None;
        let e = evaluate(&env, &a1(), &ftg, &zero_policy, 600).unwrap();
        let speed = e.distance / (e.steps as f64 * env.sim.control_dt());
        (e, speed)
    };
    let (v1, v1_speed) = run(gaitlab::robot::SimSetup::profile("gaitlab_v1").unwrap());
    eprintln!("default FTG open loop, gaitlab_v1 world: {v1:?}, {v1_speed:.3} m/s");
    assert!(
        !v1.fell && v1.steps == 600,
        "walks 600 steps without a fall: {v1:?}"
    );
    assert!(v1_speed >= 0.05, "forward speed {v1_speed} m/s");
    let (mg, mg_speed) = run(gaitlab::robot::SimSetup::default());
    eprintln!("default FTG open loop, MetaGym world: {mg:?}, {mg_speed:.3} m/s");
    assert!(mg.distance >= 0.2, "walks forward before it falls: {mg:?}");
    assert!(
        mg.distance < v1.distance,
        "MetaGym's world is the harder one: {mg:?} vs {v1:?}"
    );
}

#[test]
fn a_short_es_run_improves_on_the_default_trajectory() {
    let base = Ftg::fit(FtgConfig::default()).unwrap();
    let env = EnvConfig::default();
    let a1 = a1();
    let cfg = EsConfig {
        population: 8,
        episode_steps: 200,
        sigma: 0.02,
        ..EsConfig::default()
    };
    let mut es = Es::new(cfg, base.config.key_points.len(), 3);
    let before = evaluate(&env, &a1, &base, &zero_policy, 200)
        .unwrap()
        .episode_return;
    let mut current = base.clone();
    for _ in 0..3 {
        current = es
            .iterate(
                &base,
                &env,
                &a1,
                &zero_policy,
                &[gaitlab::env::Start::nominal()],
            )
            .unwrap()
            .0;
    }
    let after = evaluate(&env, &a1, &current, &zero_policy, 200)
        .unwrap()
        .episode_return;
    eprintln!("ES: return {before:.3} -> {after:.3}");
    assert!(after > before, "ES return {after} vs default {before}");
}

#[test]
fn etg_rl_generator_options_shift_the_cpg_and_fit_by_descent() {
    use gaitlab::ftg::{CentreSpacing, FitMethod};
    // ETG_layer's phases [-pi/2, 0]: the paper's CPG a quarter period later.
    let paper = FtgConfig::default();
    let etg = FtgConfig {
        phase_offset: -std::f64::consts::FRAC_PI_2,
        ..FtgConfig::default()
    };
    for t in [0.0, 0.05, 0.13, 0.4] {
        let (a, b) = (etg.cpg(t), paper.cpg(t - 0.25 * paper.period));
        assert!(
            (a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12,
            "t {t}"
        );
    }
    // LS_sol stops at a squared error of 1e-4 per coordinate (it does not
    // interpolate); the bias stays the prior's mean, also for moved points.
    let cfg = FtgConfig {
        centres: CentreSpacing::Etg,
        fit: FitMethod::EtgDescent,
        ..etg
    };
    let ftg = Ftg::fit(cfg.clone()).unwrap();
    for c in 0..2 {
        let err: f64 = cfg
            .key_points
            .iter()
            .zip(&cfg.key_times)
            .map(|(p, &t)| (ftg.offset(t)[c] - p[c]).powi(2))
            .sum();
        assert!(
            err <= 1e-4 && err > 1e-12,
            "coordinate {c}: squared error {err:e}"
        );
    }
    let moved: Vec<[f64; 2]> = cfg.key_points.iter().map(|p| [p[0] + 0.01, p[1]]).collect();
    let refit = Ftg::fit_points(cfg.clone(), &moved).unwrap();
    assert_eq!(refit.bias, ftg.bias, "ETG keeps the prior's bias");
    assert_ne!(refit.weights, ftg.weights);
    let ridge = Ftg::fit_points(FtgConfig::default(), &moved).unwrap();
    assert!(
        (ridge.bias[0] - ftg.bias[0] - 0.01).abs() < 1e-12,
        "ridge refits the bias"
    );
}

#[test]
fn with_several_starts_a_candidate_scores_its_mean_return() {
    use gaitlab::env::{Start, StartNoise};
    use rand::SeedableRng;
    let base = Ftg::fit(FtgConfig::default()).unwrap();
    let env = EnvConfig::default();
    let a1 = a1();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let starts = [
        Start::draw(&StartNoise::default(), &mut rng),
        Start::draw(&StartNoise::default(), &mut rng),
    ];
    let run = |starts: &[Start]| {
        let cfg = EsConfig {
            population: 3,
            episode_steps: 60,
            starts: starts.len(),
            ..EsConfig::default()
        };
        let mut es = Es::new(cfg, base.config.key_points.len(), 9);
        es.iterate(&base, &env, &a1, &zero_policy, starts)
            .unwrap()
            .1
    };
    let (a, b, both) = (run(&starts[..1]), run(&starts[1..]), run(&starts));
    assert_ne!(a.current, b.current, "two different starts");
    assert!(
        (both.current - (a.current + b.current) / 2.0).abs() < 1e-9,
        "{} vs {} and {}",
        both.current,
        a.current,
        b.current
    );
    assert_eq!(both.env_steps, a.env_steps + b.env_steps);
}
