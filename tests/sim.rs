#![allow(clippy::field_reassign_with_default, clippy::needless_range_loop)]
//! Simulation core: physics sanity, contacts, determinism and bad input.

use std::path::Path;

use gaitlab::robot::kinematics::LegGeometry;
use gaitlab::robot::run::run_drive;
use gaitlab::robot::scenario::{self, Drive};
use gaitlab::robot::{Quadruped, QuadrupedSim, RobotSpec, SimSetup};
use gaitlab::sim::{RobotModel, SimError};

fn sim() -> QuadrupedSim {
    QuadrupedSim::from_setup(&SimSetup::default()).expect("A1 world")
}

/// The A1's standing pose.
const DEFAULT_POSE: [f64; 12] = [
    0.0, 0.9, -1.8, 0.0, 0.9, -1.8, 0.0, 0.9, -1.8, 0.0, 0.9, -1.8,
];

/// The paper's world with the Aliengo.
fn aliengo_setup() -> SimSetup {
    let value =
        serde_yaml_ng::from_str("{profile: metagym, robot: assets/aliengo/robot.yaml}").unwrap();
    SimSetup::from_value(value, "test").unwrap()
}

#[test]
fn free_fall_matches_gravity() {
    // No damping, high above the ground: the base COM falls freely. Bullet
    // integrates semi-implicitly (v += g dt, then z += v dt), so after n
    // steps z = z0 - g t^2/2 - g dt t/2: g t^2/2 plus the integrator's
    // first-order term, which vanishes as dt -> 0.
    let mut setup = SimSetup::default();
    setup.base_height = 5.0;
    setup.import.linear_damping = 0.0;
    setup.import.angular_damping = 0.0;
    let mut sim = QuadrupedSim::from_setup(&setup).unwrap();
    let z0 = sim.state().unwrap().base.position[2];
    let g = -setup.engine.gravity[2];
    assert_eq!(g, 10.0, "MetaGym's gravity");
    let dt = setup.engine.time_step;
    for n in 1..=300 {
        sim.substep_torques(&[0.0; 12]).unwrap();
        let t = n as f64 * dt;
        let z = sim.world().base_state(sim.robot()).unwrap().position[2];
        let expected = z0 - 0.5 * g * t * t - 0.5 * g * dt * t;
        assert!(
            (z - expected).abs() < 1e-6,
            "step {n}: z {z} expected {expected}"
        );
    }
    let s = sim.state().unwrap();
    assert!(s.foot_contact.iter().all(|c| !c), "no contact in the air");
    assert!(s.link_contacts.iter().all(|&c| c == 0));
}

#[test]
fn stands_still_on_four_feet() {
    let mut sim = sim();
    let setup = sim.setup.clone();
    let settle = (1.0 / setup.control_dt()).round() as usize;
    for _ in 0..settle {
        sim.control_step(&DEFAULT_POSE).unwrap();
    }
    let h0 = sim.state().unwrap().base.position[2];
    assert!((0.25..=0.32).contains(&h0), "settled height {h0}");
    let hold = (5.0 / setup.control_dt()).round() as usize;
    for k in 0..hold {
        sim.control_step(&DEFAULT_POSE).unwrap();
        let s = sim.state().unwrap();
        assert!(
            (s.base.position[2] - h0).abs() < 0.005,
            "step {k}: height {}",
            s.base.position[2]
        );
        assert!(
            s.foot_contact.iter().all(|&c| c),
            "step {k}: contacts {:?}",
            s.foot_contact
        );
    }
}

/// Worst violation (rad) of any joint limit while one joint class
/// (0 abduction, 1 hip, 2 knee) of every leg is driven by a saturating
/// torque toward a limit, in the air for 1.2 s.
fn limit_violation(class: usize, split_impulse: bool) -> (f64, f64) {
    let mut setup = SimSetup::default();
    setup.base_height = 10.0;
    setup.engine.split_impulse = split_impulse;
    let mut sim = QuadrupedSim::from_setup(&setup).unwrap();
    let model = &sim.quadruped.model;
    let limits: Vec<(f64, f64)> = RobotSpec::a1()
        .motors
        .iter()
        .map(|n| {
            let l = model
                .links
                .iter()
                .find(|l| l.joint_name.as_deref() == Some(n.as_str()))
                .unwrap();
            (l.desc.lower, l.desc.upper)
        })
        .collect();
    // Knees toward their lower limit, hips and abductions toward their upper.
    let push = if class == 2 { -33.5 } else { 33.5 };
    let tau: [f64; 12] = std::array::from_fn(|i| if i % 3 == class { push } else { 0.0 });
    let mut worst: f64 = 0.0;
    for _ in 0..600 {
        sim.substep_torques(&tau).unwrap();
        let (q, _) = sim.joints().unwrap();
        for (i, &(lo, hi)) in limits.iter().enumerate() {
            worst = worst.max(lo - q[i]).max(q[i] - hi);
        }
    }
    let (q, _) = sim.joints().unwrap();
    let rest = (0..4)
        .map(|leg| {
            let i = 3 * leg + class;
            let limit = if class == 2 { limits[i].0 } else { limits[i].1 };
            (q[i] - limit).abs()
        })
        .fold(0.0, f64::max);
    (worst, rest)
}

#[test]
fn joint_limits_hold_under_saturating_torque() {
    // Bullet creates a limit row only once a joint is past its limit, so a
    // joint slamming into it overshoots by up to one step's travel, at most
    // the joint velocity cap times dt (100 rad/s x 2 ms: an unloaded thigh
    // swinging through 240 degrees in the air gets near it), before the row
    // pushes it back. Without split impulse it then rests at the limit.
    let one_step = 100.0 * 0.002;
    for class in 0..3 {
        let (worst, rest) = limit_violation(class, false);
        assert!(
            worst < one_step,
            "class {class}: transient overshoot {worst} rad"
        );
        assert!(
            rest < 0.005,
            "class {class}: rests {rest} rad from its limit"
        );
    }
    // With split impulse (pybullet's default) an overshoot deeper than the
    // split threshold (0.04) is not corrected afterwards, in pybullet too (the
    // cross-check agrees to round-off); it stays bounded by the overshoot.
    for class in 0..3 {
        let (worst, rest) = limit_violation(class, true);
        assert!(
            worst < one_step && rest < one_step,
            "class {class}: overshoot {worst}, rest {rest}"
        );
    }
}

#[test]
fn identical_runs_are_bit_identical() {
    let run = || {
        let mut sim = sim();
        let rows = scenario::smooth_random(&DEFAULT_POSE, 150, sim.setup.control_dt(), 7);
        run_drive(&mut sim, &Drive::Targets(rows)).unwrap()
    };
    assert_eq!(run(), run());
}

#[test]
fn leg_geometry_is_read_from_the_urdf() {
    // The A1's published values (Unitree a1_description), exactly.
    let a1 = Quadruped::load(&SimSetup::default()).unwrap();
    let (x, y, offset) = (0.183, 0.047, 0.08505);
    let expected = [
        (x, -y, -offset),
        (x, y, offset),
        (-x, -y, -offset),
        (-x, y, offset),
    ];
    for (leg, (hx, hy, d)) in expected.into_iter().enumerate() {
        let want = LegGeometry {
            hip: [hx, hy, 0.0],
            thigh_offset: d,
            thigh_length: 0.2,
            calf_length: 0.2,
        };
        assert_eq!(a1.legs[leg], want, "A1 leg {leg}");
    }
    assert_eq!(a1.com_offset, [0.012731, 0.002186, 0.000515]);
    let aliengo = Quadruped::load(&aliengo_setup()).unwrap();
    assert_eq!(aliengo.legs[1].hip, [0.2399, 0.051, 0.0]);
    assert_eq!(aliengo.legs[1].thigh_offset, 0.083);
    assert_eq!(aliengo.legs[1].thigh_length, 0.25);
    assert_eq!(aliengo.legs[1].calf_length, 0.25);
    assert_eq!(aliengo.com_offset, [0.008465, 0.004045, -0.000763]);
}

#[test]
fn a_leg_that_is_not_an_abduction_hip_knee_chain_is_refused() {
    let text = std::fs::read_to_string("assets/a1/a1.urdf").unwrap();
    // The knee moved forward of the hip: no longer straight below it.
    let bent = text.replacen(
        r#"<origin rpy="0 0 0" xyz="0 0 -0.2"/>"#,
        r#"<origin rpy="0 0 0" xyz="0.05 0 -0.2"/>"#,
        1,
    );
    assert_ne!(bent, text);
    let dir = std::env::temp_dir().join(format!("gaitlab-sim-bent-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = dir.join("bent.urdf");
    std::fs::write(&urdf, bent).unwrap();
    let err = Quadruped::new(RobotSpec::a1(), &urdf)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("bent.urdf") && err.contains("FR_hip_joint"),
        "{err}"
    );
    assert!(err.contains("straight below the hip"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn leg_kinematics_match_the_simulated_toes() {
    for setup in [SimSetup::default(), aliengo_setup()] {
        kinematics_match_toes(setup);
    }
}

fn kinematics_match_toes(setup: SimSetup) {
    let mut sim = QuadrupedSim::from_setup(&setup).unwrap();
    let rows = scenario::smooth_random(&setup.initial_pose, 40, sim.setup.control_dt(), 3);
    for row in rows {
        sim.control_step(&row).unwrap();
        let s = sim.state().unwrap();
        // Toe positions into the URDF base frame (COM offset undone).
        let links = sim.world().link_states(sim.robot()).unwrap();
        let base_link = &links[sim.quadruped.model.link_index("imu_link").unwrap() - 1];
        let [x, y, z, w] = base_link.orientation;
        let r = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, x, y, z));
        for leg in 0..4 {
            let world = nalgebra::Vector3::from(s.foot_position[leg])
                - nalgebra::Vector3::from(base_link.position);
            let local = r.inverse() * world;
            let q = [s.q[3 * leg], s.q[3 * leg + 1], s.q[3 * leg + 2]];
            let fk = sim.quadruped.legs[leg].foot_position(q);
            for a in 0..3 {
                assert!(
                    (fk[a] - local[a]).abs() < 1e-9,
                    "leg {leg} axis {a}: fk {fk:?} sim {local:?}"
                );
            }
        }
    }
}

#[test]
fn links_in_pybullet_order() {
    let model = RobotModel::from_urdf("assets/a1/a1.urdf").unwrap();
    let names: Vec<&str> = model.links.iter().map(|l| l.name.as_str()).collect();
    assert_eq!(
        &names[..8],
        &[
            "trunk",
            "imu_link",
            "FR_hip",
            "FR_upper_shoulder",
            "FR_upper",
            "FR_lower",
            "FR_toe",
            "FL_hip"
        ]
    );
    assert_eq!(model.links.len(), 22);
    assert_eq!(model.dof_names(), RobotSpec::a1().motors.to_vec());
}

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn temp_dir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("gaitlab-test-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn bad_urdf_inputs_name_the_file_and_element() {
    let dir = temp_dir("urdf");
    let missing = dir.join("nope.urdf");
    let e = RobotModel::from_urdf(&missing).unwrap_err().to_string();
    assert!(e.contains("nope.urdf") && e.contains("cannot read"), "{e}");

    let bad = write(&dir, "bad.urdf", "<robot name='x'><link name='a'></robot>");
    let e = RobotModel::from_urdf(&bad).unwrap_err().to_string();
    assert!(e.contains("bad.urdf") && e.contains("malformed"), "{e}");

    let dangling = write(
        &dir,
        "dangling.urdf",
        "<robot name='x'><link name='a'/><joint name='j' type='revolute'><parent link='a'/>\
         <child link='ghost'/><axis xyz='0 1 0'/><limit lower='-1' upper='1' effort='1' velocity='1'/></joint></robot>",
    );
    let e = RobotModel::from_urdf(&dangling).unwrap_err().to_string();
    assert!(
        e.contains("dangling.urdf") && e.contains("joint 'j'") && e.contains("ghost"),
        "{e}"
    );

    let text = std::fs::read_to_string("assets/a1/a1.urdf")
        .unwrap()
        .replace("RL_lower_joint", "RL_knee_joint");
    let renamed = write(&dir, "renamed.urdf", &text);
    let mut setup = SimSetup::default();
    setup.urdf = renamed;
    let e = QuadrupedSim::from_setup(&setup).err().unwrap().to_string();
    assert!(
        e.contains("renamed.urdf") && e.contains("'RL_lower_joint'") && e.contains("RL_knee_joint"),
        "{e}"
    );

    let e = QuadrupedSim::from_setup(&SimSetup {
        urdf: dir.join("absent.urdf"),
        ..SimSetup::default()
    })
    .err()
    .unwrap()
    .to_string();
    assert!(e.contains("absent.urdf"), "{e}");
}

#[test]
fn bad_settings_file_names_the_key() {
    let dir = temp_dir("settings");
    let p = write(&dir, "s.yaml", "engine:\n  time_stpe: 0.002\n");
    let e = SimSetup::from_yaml_file(&p).unwrap_err().to_string();
    assert!(e.contains("s.yaml") && e.contains("time_stpe"), "{e}");
    let p = write(&dir, "t.yaml", "substeps: 0\n");
    let e = SimSetup::from_yaml_file(&p).unwrap_err().to_string();
    assert!(e.contains("t.yaml") && e.contains("substeps"), "{e}");
    let metagym = SimSetup::from_yaml_file(Path::new("experiments/sim/metagym.yaml")).unwrap();
    assert_eq!(
        metagym,
        SimSetup::default(),
        "experiments/sim/metagym.yaml spells out the defaults"
    );
    assert_eq!(SimSetup::profile("metagym").unwrap(), metagym);
    for name in ["etgrl_train", "pybullet", "gaitlab_v1", "mujoco"] {
        let file = format!("experiments/sim/{name}.yaml");
        assert_eq!(
            SimSetup::profile(name).unwrap(),
            SimSetup::from_yaml_file(Path::new(&file)).unwrap(),
            "the embedded profile is the file"
        );
    }
    let e = SimSetup::profile("bulet").unwrap_err().to_string();
    assert!(e.contains("bulet") && e.contains("etgrl_train"), "{e}");
}

#[test]
fn the_mujoco_profile_is_the_paper_world_in_mujoco() {
    // experiments/sim/mujoco.yaml starts from metagym.yaml: every shared
    // setting is the paper's, and only the engine changes.
    let mujoco = SimSetup::profile("mujoco").unwrap();
    let settings = mujoco.mujoco.clone().expect("the profile names MuJoCo");
    assert_eq!(
        SimSetup {
            mujoco: None,
            ..mujoco.clone()
        },
        SimSetup::default()
    );
    // Its values are MuJoCo's defaults but for the friction rule.
    assert_eq!(
        settings,
        gaitlab::sim::MujocoSettings {
            friction_combination: gaitlab::sim::mujoco::FrictionCombination::Product,
            ..Default::default()
        }
    );
    // `engine: mujoco` in a mapping is short for the profile's settings.
    let value = serde_yaml_ng::from_str("engine: mujoco\nsubsteps: 10\n").unwrap();
    let short = SimSetup::from_value(value, "test").unwrap();
    assert_eq!(short.mujoco, Some(settings));
    assert_eq!(short.substeps, 10);
    let value = serde_yaml_ng::from_str("profile: mujoco\nengine: bullet\n").unwrap();
    assert_eq!(
        SimSetup::from_value(value, "test").unwrap(),
        SimSetup::default()
    );
    let value = serde_yaml_ng::from_str("engine: mjc\n").unwrap();
    let e = SimSetup::from_value(value, "test").unwrap_err().to_string();
    assert!(e.contains("engine") && e.contains("mjc"), "{e}");
    let value = serde_yaml_ng::from_str("engine: mujoco\nmujoco: {condim: 2}\n").unwrap();
    let e = SimSetup::from_value(value, "test").unwrap_err().to_string();
    assert!(e.contains("mujoco.condim"), "{e}");
}

#[test]
fn pybullet_defaults_are_its_single_precision_values() {
    // Bullet's btMultiBody and btContactSolverInfo hold these as floats;
    // pybullet never overwrites them.
    let e = gaitlab::sim::EngineSettings::default();
    assert_eq!(e.split_impulse_penetration_threshold, -0.04f32 as f64);
    assert_eq!(e.restitution_velocity_threshold, 0.2f32 as f64);
    assert_ne!(e.restitution_velocity_threshold, 0.2);
    assert!(e.cone_friction);
    let i = gaitlab::sim::ImportOptions::default();
    assert_eq!(i.linear_damping, 0.03999999910593033);
    assert_eq!(i.angular_damping, 0.03999999910593033);
    let plain = SimSetup::profile("pybullet").unwrap();
    assert_eq!(
        plain.engine.split_impulse_penetration_threshold,
        e.split_impulse_penetration_threshold
    );
    assert_eq!(plain.import, i);
}

#[test]
fn link_dynamics_scale_mass_and_name_a_missing_link() {
    // Heavier legs sink the standing robot lower than the URDF's masses.
    let height = |setup: &SimSetup| {
        let mut sim = QuadrupedSim::from_setup(setup).unwrap();
        for _ in 0..40 {
            sim.control_step(&DEFAULT_POSE).unwrap();
        }
        sim.state().unwrap().base.position[2]
    };
    let base = SimSetup::default();
    let mut heavy = base.clone();
    heavy.link_dynamics = vec![gaitlab::robot::LinkDynamics {
        link: "trunk".into(),
        mass_scale: 3.0,
        inertia_scale: [3.0; 3],
    }];
    assert!(height(&heavy) < height(&base) - 1e-3);
    heavy.link_dynamics[0].link = "FR_tail".into();
    let e = QuadrupedSim::from_setup(&heavy).err().unwrap().to_string();
    assert!(e.contains("FR_tail"), "{e}");
}

#[test]
fn nan_inputs_are_errors() {
    let mut sim = sim();
    let mut target = DEFAULT_POSE;
    target[4] = f64::NAN;
    assert!(matches!(
        sim.control_step(&target),
        Err(SimError::NonFinite { .. })
    ));
    let mut tau = [0.0; 12];
    tau[0] = f64::INFINITY;
    assert!(matches!(
        sim.substep_torques(&tau),
        Err(SimError::NonFinite { .. })
    ));
    // Nothing reached Bullet: the robot still stands normally afterwards.
    sim.control_step(&DEFAULT_POSE).unwrap();
    assert!(sim.state().unwrap().base.position[2].is_finite());
}

#[test]
fn a_blown_up_simulation_is_reported() {
    // An absurdly stiff, unclipped PD at a coarse time step diverges.
    let mut setup = SimSetup::default();
    setup.engine.time_step = 0.02;
    setup.motor.kp = [1e7; 12];
    setup.motor.torque_limit = 1e12;
    let mut sim = QuadrupedSim::from_setup(&setup).unwrap();
    let mut target = DEFAULT_POSE;
    target[1] = 2.0;
    let mut result = Ok(0.0);
    for _ in 0..50 {
        result = sim.control_step(&target);
        if result.is_err() {
            break;
        }
    }
    match result {
        Err(SimError::BlownUp { message, .. }) => assert!(!message.is_empty()),
        other => panic!("expected a blow-up, got {other:?}"),
    }
}

#[test]
fn targets_csv_errors_name_the_line() {
    let dir = temp_dir("targets");
    let p = write(&dir, "short.csv", "a,b\n1,2,3\n");
    let e = scenario::read_targets_csv(&p).unwrap_err().to_string();
    assert!(
        e.contains("short.csv") && e.contains("line 2") && e.contains("3 columns"),
        "{e}"
    );
    let rows = scenario::trot(&DEFAULT_POSE, 10, 0.026, 0.5);
    let ok = dir.join("ok.csv");
    scenario::write_targets_csv(&ok, &rows).unwrap();
    assert_eq!(scenario::read_targets_csv(&ok).unwrap(), rows);
}

#[test]
fn leg_inverse_kinematics_round_trips() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let legs = Quadruped::load(&SimSetup::default()).unwrap().legs;
    let mut checked = 0;
    for _ in 0..20_000 {
        let leg = &legs[rng.gen_range(0..4)];
        let q: [f64; 3] = [
            rng.gen_range(-0.8..0.8),
            rng.gen_range(-1.0..2.5),
            rng.gen_range(-2.69..-0.92),
        ];
        // The A1 branch: foot below the hip pitch axis.
        let below = 0.2 * q[1].cos() + 0.2 * (q[1] + q[2]).cos() > 0.01;
        if !below {
            continue;
        }
        let p = leg.foot_position(q);
        let ik = leg.inverse(p);
        assert!(!ik.clamped, "reachable target flagged: q {q:?}");
        let back = leg.foot_position(ik.q);
        for a in 0..3 {
            assert!(
                (back[a] - p[a]).abs() < 1e-9,
                "FK(IK(p)) != p for q {q:?}: {back:?} vs {p:?}"
            );
            assert!(
                (ik.q[a] - q[a]).abs() < 1e-7,
                "IK(FK(q)) != q: {:?} vs {q:?}",
                ik.q
            );
        }
        checked += 1;
    }
    assert!(checked > 5_000);
    // Out of reach: clamped and flagged, never NaN.
    for target in [
        [0.183, -0.13, -1.0],
        [0.183, -0.13, 0.0],
        [0.183, -0.047, 0.0],
        [5.0, 5.0, 5.0],
    ] {
        let ik = legs[0].inverse(target);
        assert!(ik.clamped, "{target:?} is out of reach");
        assert!(ik.q.iter().all(|v| v.is_finite()), "{target:?}: {:?}", ik.q);
    }
}

#[test]
fn mujoco_readouts_leave_the_state_alone() {
    // MuJoCo's mj_kinematics renormalizes the free joint's quaternion in
    // qpos; the world restores it, so reading the state as often as one
    // likes gives the trajectory of reading it once.
    let setup = SimSetup::profile("mujoco").unwrap();
    let targets = scenario::trot(&setup.initial_pose, 60, setup.control_dt(), 0.5);
    let run = |reads: usize| {
        let mut sim = QuadrupedSim::from_setup(&setup).unwrap();
        let mut out = Vec::new();
        for row in &targets {
            sim.control_step(row).unwrap();
            for _ in 0..reads {
                sim.state().unwrap();
            }
            out.push(sim.state().unwrap());
        }
        out
    };
    assert_eq!(run(0), run(3));
}

#[test]
fn the_mujoco_model_is_the_bullet_robot() {
    // The MJCF written from the parsed URDF carries the masses and
    // principal inertias Bullet's import computes, the URDF's joint ranges,
    // and a motor per joint; both robots load and stand.
    use gaitlab::sim::World;
    for spec in ["assets/a1/robot.yaml", "assets/aliengo/robot.yaml"] {
        let bullet = SimSetup::default().with_robot(Path::new(spec)).unwrap();
        let mujoco = SimSetup {
            mujoco: SimSetup::profile("mujoco").unwrap().mujoco,
            ..bullet.clone()
        };
        let a = Quadruped::load(&bullet).unwrap();
        let mass = gaitlab::sim::mujoco::bullet_mass_properties(&a.model, &bullet.import).unwrap();
        let sim = QuadrupedSim::from_setup(&mujoco).unwrap();
        let World::Mujoco(world) = sim.world() else {
            panic!("{spec}: the MuJoCo world")
        };
        let mjcf = world.mjcf();
        let total: f64 = mass.iter().map(|m| m.mass).sum();
        let written: f64 = mjcf
            .split(r#" mass=""#)
            .skip(1)
            .map(|s| s[..s.find('"').unwrap()].parse::<f64>().unwrap())
            .sum();
        assert_eq!(written, total, "{spec}: the robot's mass");
        assert_eq!(
            mjcf.matches("<body ").count(),
            a.model.links.len(),
            "{spec}: a body per link"
        );
        assert_eq!(
            mjcf.matches("<motor ").count(),
            12,
            "{spec}: a motor per joint"
        );
        for l in a
            .model
            .links
            .iter()
            .filter(|l| l.desc.lower <= l.desc.upper && l.desc.upper != 0.0)
        {
            let range = format!(r#"range="{} {}""#, l.desc.lower, l.desc.upper);
            assert!(mjcf.contains(&range), "{spec}: {} {range}", l.name);
        }
        let mut sim = sim;
        let states = run_drive(
            &mut sim,
            &Drive::Targets(scenario::stand(&mujoco.initial_pose, 77)),
        )
        .unwrap();
        let z = states.last().unwrap().base.position[2];
        assert!(z > 0.2, "{spec}: stands in MuJoCo (base at {z} m)");
    }
}
