//! The gait environment: observation slices, reward terms, termination,
//! episodes, vectorised stepping and bad input.
#![allow(clippy::field_reassign_with_default, clippy::needless_range_loop)]

use gaitlab::env::observation::{self, observe, OBS_DIM};
use gaitlab::env::reward::{reward, RewardInput};
use gaitlab::env::Term;
use gaitlab::env::{
    fall_reason, EndReason, EnvConfig, EnvError, GaitEnv, Normalization, RewardConfig, RewardKind,
    TerminationConfig, VecEnv,
};
use gaitlab::robot::{RobotSpec, RobotState};

/// The A1's standing pose.
const DEFAULT_POSE: [f64; 12] = [
    0.0, 0.9, -1.8, 0.0, 0.9, -1.8, 0.0, 0.9, -1.8, 0.0, 0.9, -1.8,
];
use gaitlab::sim::SimError;
use rand::{Rng, SeedableRng};

fn quat_rpy(roll: f64, pitch: f64, yaw: f64) -> [f64; 4] {
    let q = nalgebra::UnitQuaternion::from_euler_angles(roll, pitch, yaw);
    [q.i, q.j, q.k, q.w]
}

/// A standing robot: base at 0.27 m, feet 0.27 m below in the base frame.
fn standing_state() -> RobotState {
    let mut s = RobotState::default();
    s.base.position = [0.0, 0.0, 0.27];
    s.base.orientation = [0.0, 0.0, 0.0, 1.0];
    s.q = DEFAULT_POSE;
    s.foot_contact = [true; 4];
    for (f, (x, y)) in [(0.18, -0.13), (0.18, 0.13), (-0.18, -0.13), (-0.18, 0.13)]
        .iter()
        .enumerate()
    {
        s.foot_position[f] = [*x, *y, 0.0];
    }
    s
}

#[test]
fn observation_slices_match_a_hand_built_state() {
    let mut s = standing_state();
    let yaw = 0.3f64;
    s.rpy = [0.05, -0.02, yaw];
    s.base.orientation = quat_rpy(0.05, -0.02, yaw);
    s.base.linear_velocity = [0.5 * yaw.cos(), 0.5 * yaw.sin(), 0.01]; // 0.5 m/s along the heading
    s.base.angular_velocity = [0.0, 0.0, 0.2];
    s.foot_contact = [true, false, false, true];
    s.qd = std::array::from_fn(|i| i as f64 * 0.1);
    s.q[1] += 0.05;
    let ftg: [f64; 12] = std::array::from_fn(|i| 0.01 * i as f64);
    let mut raw = [0.0; OBS_DIM];
    let pose = RobotSpec::a1().default_pose;
    observe(&s, &ftg, Normalization::Raw, &pose, &mut raw);
    let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
    assert!(
        close(raw[0], 0.5) && close(raw[1], 0.0) && close(raw[2], 0.01),
        "yaw-frame velocity {:?}",
        &raw[0..3]
    );
    assert_eq!(&raw[observation::CONTACTS], &[1.0, 0.0, 0.0, 1.0]);
    assert_eq!(&raw[observation::RPY], &[0.05, -0.02, yaw]);
    // World yaw rate 0.2 seen in the tilted body frame.
    let r = nalgebra::UnitQuaternion::from_euler_angles(0.05, -0.02, yaw);
    let body = r.inverse() * nalgebra::Vector3::new(0.0, 0.0, 0.2);
    for i in 0..3 {
        assert!(close(raw[10 + i], body[i]));
    }
    assert_eq!(&raw[observation::JOINT_ANGLES], &s.q);
    assert_eq!(&raw[observation::JOINT_VELOCITIES], &s.qd);
    assert_eq!(&raw[observation::FTG_SIGNAL], &ftg);

    let mut etg = [0.0; OBS_DIM];
    observe(&s, &ftg, Normalization::Etg, &pose, &mut etg);
    assert!(close(etg[0], 5.0), "velocity / 0.1");
    assert!(close(etg[7], 0.5) && close(etg[9], yaw / 0.1), "rpy / 0.1");
    assert!(close(etg[12], body[2] / 0.5), "rates / 0.5");
    assert!(close(etg[14], 0.5) && close(etg[13], 0.0), "(q - q0) / 0.1");
    assert!(close(etg[26], 0.1), "qdot / 1");
    assert!(
        close(etg[37], (0.0 - 2.1505982e-02) / 4.5967497e-02),
        "FTG with ETG's mean and std"
    );
    assert_eq!(&etg[observation::CONTACTS], &[1.0, 0.0, 0.0, 1.0]);
}

fn input(s: &RobotState) -> RewardInput<'_> {
    RewardInput {
        state: s,
        previous_base: s.base.position,
        previous_feet: s.foot_position,
        control_dt: 0.026,
        energy: 0.0,
        collisions: 0,
        terminated: false,
    }
}

#[test]
fn paper_reward_terms_by_hand() {
    let cfg = RewardConfig::default();
    // Base moving at 0.5 m/s, feet at 0.1 m/s each.
    let mut s = standing_state();
    s.base.linear_velocity = [0.5, 0.0, 0.0];
    s.foot_velocity = [[0.1, 0.0, 0.0]; 4];
    let t = reward(&cfg, &input(&s));
    assert!((t[Term::Velocity] - 0.5).abs() < 1e-12);
    assert!((t[Term::Feet] - 0.2 * 0.4).abs() < 1e-12);
    assert_eq!(
        (
            t[Term::Posture],
            t[Term::Collision],
            t[Term::LostContact],
            t[Term::Energy]
        ),
        (0.0, 0.0, 0.0, 0.0)
    );
    // Tilted by 0.1 rad roll and 0.1 pitch: -0.3 sqrt(0.02).
    let mut s = standing_state();
    s.rpy = [0.1, 0.1, 0.0];
    let t = reward(&cfg, &input(&s));
    assert!((t[Term::Posture] + 0.3 * 0.02f64.sqrt()).abs() < 1e-12);
    // A thigh on the ground: one non-foot link in contact.
    let s = standing_state();
    let mut i = input(&s);
    i.collisions = 1;
    assert!((reward(&cfg, &i)[Term::Collision] + 0.1).abs() < 1e-12);
    // Three feet in the air: -0.1 max(3 - 2, 0); two in the air: nothing.
    let mut s = standing_state();
    s.foot_contact = [true, false, false, false];
    assert!((reward(&cfg, &input(&s))[Term::LostContact] + 0.1).abs() < 1e-12);
    s.foot_contact = [true, true, false, false];
    assert_eq!(reward(&cfg, &input(&s))[Term::LostContact], 0.0);
    // Energy 2 J in the step: -0.2.
    let s = standing_state();
    let mut i = input(&s);
    i.energy = 2.0;
    let t = reward(&cfg, &i);
    assert!((t[Term::Energy] + 0.2).abs() < 1e-12);
    assert!((t.sum() + 0.2).abs() < 1e-12);
}

#[test]
fn etg_reward_caps_speed_and_penalises_termination() {
    let cfg = RewardConfig {
        kind: RewardKind::Etg,
        ..Default::default()
    };
    let mut s = standing_state();
    s.base.position[0] = 0.026 * 2.0; // 2 m/s over the step
    let mut i = input(&s);
    i.previous_base = [0.0, 0.0, 0.27];
    i.terminated = true;
    let t = reward(&cfg, &i);
    assert!(
        (t[Term::Velocity] - 0.6).abs() < 1e-12,
        "capped at the desired 0.6 m/s: {}",
        t[Term::Velocity]
    );
    assert_eq!(t[Term::Termination], -1.0);
    assert!(
        t[Term::Posture] > 0.29,
        "upright bonus near 0.3 at full speed: {}",
        t[Term::Posture]
    );
}

#[test]
fn each_fall_rule() {
    let t = TerminationConfig::default();
    let s = standing_state();
    assert_eq!(fall_reason(&t, &s, &[]), None);
    let mut tilted = standing_state();
    tilted.base.orientation = quat_rpy(61f64.to_radians(), 0.0, 0.0);
    assert_eq!(fall_reason(&t, &tilted, &[]), Some(EndReason::Tilt));
    let mut low = standing_state();
    low.base.position[2] = 0.09;
    assert_eq!(fall_reason(&t, &low, &[]), Some(EndReason::BaseTooLow));
    let mut foot_up = standing_state();
    foot_up.foot_position[2][2] = 0.3;
    assert_eq!(
        fall_reason(&t, &foot_up, &[]),
        Some(EndReason::FootAboveBase)
    );
    let mut yawed = standing_state();
    yawed.rpy[2] = 0.61;
    yawed.base.orientation = quat_rpy(0.0, 0.0, 0.61);
    // Feet rotate with the body so that only the yaw rule fires.
    for p in yawed.foot_position.iter_mut() {
        let v = nalgebra::UnitQuaternion::from_euler_angles(0.0, 0.0, 0.61)
            * nalgebra::Vector3::new(p[0], p[1], p[2] - 0.27);
        *p = [v[0], v[1], v[2] + 0.27];
    }
    // The paper's rule (the default) has no heading limit; ETG-RL's 0.6.
    assert_eq!(fall_reason(&t, &yawed, &[]), None);
    let etg = TerminationConfig {
        max_abs_yaw: Some(0.6),
        ..t.clone()
    };
    assert_eq!(fall_reason(&etg, &yawed, &[]), Some(EndReason::Yaw));
    let stuck = TerminationConfig {
        stuck_window: 10,
        ..t.clone()
    };
    let still = vec![[0.0, 0.0, 0.27]; 10];
    assert_eq!(fall_reason(&stuck, &s, &still), Some(EndReason::Stuck));
    assert_eq!(fall_reason(&stuck, &s, &still[..9]), None);
}

fn env(config: EnvConfig) -> GaitEnv {
    GaitEnv::from_config(config, 1).unwrap()
}

#[test]
fn standing_still_is_truncated_at_600_steps() {
    let mut e = env(EnvConfig::default());
    e.reset().unwrap();
    for k in 1..=600 {
        let step = e.step(&[0.0; 12]).unwrap();
        assert!(
            !step.terminated,
            "standing robot fell at step {k}: {:?}",
            step.end
        );
        assert_eq!(step.truncated, k == 600, "step {k}");
        if k == 600 {
            assert_eq!(step.end, Some(EndReason::TimeLimit));
        }
    }
}

fn limp(termination: TerminationConfig) -> GaitEnv {
    let mut config = EnvConfig::default();
    config.sim.motor.kp = [0.0; 12];
    config.sim.motor.kd = [0.0; 12];
    config.termination = termination;
    let mut e = env(config);
    e.reset().unwrap();
    e
}

/// Fall rules that never fire.
fn never() -> TerminationConfig {
    TerminationConfig {
        max_tilt_deg: 180.0,
        min_foot_depth: -10.0,
        foot_above_base: false,
        max_abs_yaw: None,
        ..Default::default()
    }
}

#[test]
fn zero_torque_falls() {
    let mut e = limp(TerminationConfig::default());
    let ended = (0..200)
        .map(|_| e.step(&[0.0; 12]).unwrap())
        .find(|s| s.terminated)
        .and_then(|s| s.end);
    assert_eq!(ended, Some(EndReason::BaseTooLow));
}

#[test]
fn links_on_the_ground_are_collisions() {
    // Limp for 3 s with no fall rule: the trunk and legs end up on the ground.
    let mut e = limp(never());
    let mut last = None;
    for _ in 0..115 {
        last = Some(e.step(&[0.0; 12]).unwrap());
    }
    let s = last.unwrap();
    let n_links = e.sim().quadruped.model.links.len();
    let feet = e.sim().quadruped.foot_links;
    let touching = (0..n_links)
        .filter(|k| !feet.contains(k) && e.state().link_contacts[*k] > 0)
        .count();
    assert!(touching > 0, "non-foot links on the ground");
    assert!(
        (s.terms[Term::Collision] + 0.1 * touching as f64).abs() < 1e-12,
        "{} for {touching} links",
        s.terms[Term::Collision]
    );
}

#[test]
fn bad_actions_name_the_environment_and_step() {
    let mut e = env(EnvConfig::default());
    e.index = 3;
    e.reset().unwrap();
    e.step(&[0.0; 12]).unwrap();
    let err = e.step(&[0.0; 11]).unwrap_err();
    assert!(
        matches!(
            err,
            EnvError::ActionLength {
                env: 3,
                step: 1,
                got: 11
            }
        ),
        "{err}"
    );
    let mut a = [0.0; 12];
    a[5] = f64::NAN;
    let msg = e.step(&a).unwrap_err().to_string();
    assert!(
        msg.contains("environment 3") && msg.contains("step 1") && msg.contains("action 5"),
        "{msg}"
    );
    a[5] = f64::INFINITY;
    assert!(matches!(
        e.step(&a),
        Err(EnvError::NonFiniteAction { index: 5, .. })
    ));
    // Out-of-range actions are clipped, not errors.
    let targets = e.targets(&[5.0; 12]);
    assert!((targets[0] - (DEFAULT_POSE[0] + 0.3)).abs() < 1e-12);
}

#[test]
fn a_blow_up_is_reported_as_such_not_as_a_fall() {
    // The stiff unclipped PD of the simulation test, with no fall rule.
    let mut config = EnvConfig::default();
    config.sim.engine.time_step = 0.02;
    config.sim.motor.kp = [1e7; 12];
    config.sim.motor.torque_limit = 1e12;
    config.residual_bound = 1.1;
    config.termination = never();
    let mut e = env(config);
    e.reset().unwrap();
    let mut outcome = None;
    let mut action = [0.0; 12];
    action[1] = 1.0;
    for _ in 0..50 {
        match e.step(&action) {
            Ok(s) if s.terminated => {
                outcome = Some(format!("a fall: {:?}", s.end));
                break;
            }
            Ok(_) => {}
            Err(err) => {
                assert!(
                    matches!(
                        err,
                        EnvError::Sim {
                            source: SimError::BlownUp { .. },
                            ..
                        }
                    ),
                    "{err}"
                );
                assert!(err.to_string().contains("blew up"));
                return;
            }
        }
    }
    panic!("expected a blow-up, got {outcome:?}");
}

fn rollout(threads: usize) -> (Vec<f64>, Vec<f64>, usize) {
    rollout_in(EnvConfig::default(), threads)
}

fn rollout_in(mut config: EnvConfig, threads: usize) -> (Vec<f64>, Vec<f64>, usize) {
    config.episode_steps = 40;
    config.initial_joint_noise = 0.05;
    let mut v = VecEnv::new(&config, 4, 11, threads).unwrap();
    v.reset().unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let (mut rewards, mut obs, mut episodes) = (vec![], vec![], 0);
    for _ in 0..90 {
        let actions: Vec<[f64; 12]> = (0..4)
            .map(|_| std::array::from_fn(|_| rng.gen_range(-1.0..1.0)))
            .collect();
        let s = v.step(&actions).unwrap();
        rewards.extend(&s.rewards);
        obs.extend(s.obs.iter().flatten());
        episodes += s.episodes.len();
    }
    (rewards, obs, episodes)
}

#[test]
fn vec_env_is_identical_for_any_thread_count() {
    let one = rollout(1);
    assert!(one.2 >= 8, "episodes ended and auto-reset ({})", one.2);
    assert_eq!(one, rollout(2));
    assert_eq!(one, rollout(3));
}

#[test]
fn the_mujoco_vec_env_is_identical_for_any_thread_count_and_not_bullets() {
    let config = EnvConfig {
        sim: gaitlab::robot::SimSetup::profile("mujoco").unwrap(),
        ..EnvConfig::default()
    };
    let one = rollout_in(config.clone(), 1);
    assert!(one.2 >= 8, "episodes ended and auto-reset ({})", one.2);
    assert_eq!(one, rollout_in(config, 2));
    assert_ne!(one.1, rollout(1).1, "another engine, other observations");
}

#[test]
fn episode_statistics_add_up() {
    let mut config = EnvConfig::default();
    config.episode_steps = 30;
    let mut v = VecEnv::new(&config, 2, 3, 2).unwrap();
    v.reset().unwrap();
    let mut sums = [0.0; 2];
    for k in 0..30 {
        let s = v.step(&[[0.0; 12]; 2]).unwrap();
        for i in 0..2 {
            sums[i] += s.rewards[i];
        }
        assert_eq!(s.episodes.len(), if k == 29 { 2 } else { 0 });
        if k == 29 {
            for e in &s.episodes {
                assert!((e.episode_return - sums[e.env]).abs() < 1e-9);
                assert!(
                    (e.terms.sum() - e.episode_return).abs() < 1e-9,
                    "scale 1: terms add to the return"
                );
                assert_eq!((e.length, e.fell, e.end), (30, false, EndReason::TimeLimit));
                assert!(s.truncated[e.env] && s.final_obs[e.env].is_some());
            }
        }
    }
}

#[test]
fn the_etgrl_layer_reads_as_metagym_resets_with_a_zero_step_and_differences_angles() {
    use gaitlab::env::EnvLayer;
    let time = |env: &GaitEnv| env.sim().world().time();
    let mut gaitlab = GaitEnv::from_config(EnvConfig::default(), 0).unwrap();
    let t0 = time(&gaitlab);
    gaitlab.reset().unwrap();
    assert_eq!(
        time(&gaitlab),
        t0,
        "the gaitlab layer resets without stepping"
    );
    let cfg = EnvConfig {
        layer: EnvLayer::Etgrl,
        ..EnvConfig::default()
    };
    let dt = cfg.sim.control_dt();
    let mut env = GaitEnv::from_config(cfg, 0).unwrap();
    let t0 = time(&env);
    let first = env.reset().unwrap();
    assert!(
        (time(&env) - t0 - dt).abs() < 1e-12,
        "RewardShaping.reset's zero-action control step"
    );
    assert_eq!(
        env.steps_in_episode(),
        0,
        "the zero step is not an episode step"
    );
    // Roll, pitch and yaw are relative to the reset reading, not zero.
    assert!(first[observation::RPY].iter().any(|v| *v != 0.0));
    let mut previous = first;
    for _ in 0..3 {
        let obs = env.step(&[0.2; 12]).unwrap().obs;
        // "Joint velocities": differences of the (delayed) angles over the
        // control step; the angles are (q - q0) / 0.1.
        for j in 0..12 {
            let angle = |o: &[f64; OBS_DIM]| o[observation::JOINT_ANGLES.start + j];
            let expected = 0.1 * (angle(&obs) - angle(&previous)) / dt;
            let got = obs[observation::JOINT_VELOCITIES.start + j];
            assert!(
                (got - expected).abs() < 1e-9,
                "joint {j}: {got} vs {expected}"
            );
        }
        // The sensors are one substep late: not the newest joint angles.
        let q = env.state().q;
        let newest: Vec<f64> = (0..12).map(|j| (q[j] - DEFAULT_POSE[j]) / 0.1).collect();
        assert_ne!(&obs[observation::JOINT_ANGLES], newest.as_slice());
        previous = obs;
    }
}
