# ETG-RL train.py's world: MetaGym's A1GymEnv (experiments/sim/metagym.yaml)
# with the fixed dynamic_param train.py loads from
# data/sigma0.5_exp0_dynamic_param9027.npy (PaddlePaddle/PaddleRobotics,
# QuadrupedalRobots/ETGRL, commit e881273; the file was deleted in 9bd8581
# while train.py still loads it). Decoded by train.py's param2dynamic_dict;
# the dict is tests/metagym/etgrl_train_dynamic_param.json. LocomotionGymEnv
# applies it at every reset: gravity, foot friction, PD gains, base mass and
# inertia, leg masses and inertias, and a control latency on the policy's
# observation. Which of the two MetaGym worlds the paper trained in is not
# known. Checked against MetaGym's real env by `gaitlab crosscheck --metagym`.
# The A1's randomized world: the motor gains and link_dynamics below are
# the A1's; the rest of the robot (urdf, base_height, initial_pose) is the
# robot spec's.
robot: assets/a1/robot.yaml
engine:
  time_step: 0.002            # pybullet 1/240
  gravity: [0.41352219542327723, 0.09947531580999074, -10.59632405010634]  # dynamic_param gravity
  solver_iterations: 23       # pybullet 50; LocomotionGymEnv: int(300 / 13)
  erp: 0.2
  contact_erp: 0.08
  friction_erp: 0.2
  global_cfm: 0.0
  split_impulse: true
  split_impulse_penetration_threshold: -0.03999999910593033  # -0.04f, pybullet's
  linear_slop: 1.0e-5
  warmstarting_factor: 0.1
  restitution_velocity_threshold: 0.20000000298023224  # 0.2f, pybullet's
  least_squares_residual_threshold: 1.0e-7
  contact_breaking_threshold: 0.02
  broadphase_margin: 0.0
  cone_friction: false        # pybullet on; reset: enableConeFriction=0
import:
  self_collision: false
  inertia_from_file: false
  implicit_cylinder: false
  cylinder_hull_segments: 32
  collision_margin: 0.001
  linear_damping: 0.0         # pybullet 0.04f; _RemoveDefaultJointDamping
  angular_damping: 0.0        # pybullet 0.04f; _RemoveDefaultJointDamping
  max_applied_impulse: 1000.0
  max_coordinate_velocity: 100.0
  disabled_motor_rows: true
  broadphase_self_pairs: true
ground:
  shape: plane                # plane_implicit.urdf (a static plane)
  lateral_friction: 5.0       # plane_implicit.urdf 0.9; MetaGym sets 5
  size: [200.0, 200.0, 10.0]
motor:
  # dynamic_param motor_kp, motor_kd (SetMotorGains)
  kp: [120.0, 120.0, 120.0, 105.55296115323037, 120.0, 96.4667559042115, 68.69386745842611, 79.79617796893079, 120.0, 120.0, 89.77961347902786, 120.0]
  kd: [2.0, 3.666681936263326, 3.862176373371481, 2.0, 4.0, 2.4546531767465742, 2.0, 4.0, 4.0, 2.0, 4.0, 4.0]
  torque_limit: 33.5
foot_lateral_friction: 0.2915556863982499   # dynamic_param footfriction
link_dynamics:  # SetBaseMasses/Inertias, SetLegMasses/Inertias. MetaGym's leg list is
  # its _leg_link_ids (lower and toe links, in link order) then the upper links;
  # legmass[i % 3] and leginertia[i] index that list
  - {link: trunk, mass_scale: 1.2519004691830824, inertia_scale: [0.885632110126088, 2.0, 0.29435348035607356]}
  - {link: FR_lower, mass_scale: 2.0, inertia_scale: [0.1, 0.1, 0.1]}
  - {link: FR_toe, mass_scale: 2.0, inertia_scale: [1.951310183302938, 1.951310183302938, 1.951310183302938]}
  - {link: FL_lower, mass_scale: 2.0, inertia_scale: [0.1, 0.1, 0.1]}
  - {link: FL_toe, mass_scale: 2.0, inertia_scale: [0.6704405395306745, 0.6704405395306745, 0.6704405395306745]}
  - {link: RR_lower, mass_scale: 2.0, inertia_scale: [2.0, 2.0, 2.0]}
  - {link: RR_toe, mass_scale: 2.0, inertia_scale: [0.2444070095300077, 0.2444070095300077, 0.2444070095300077]}
  - {link: RL_lower, mass_scale: 2.0, inertia_scale: [2.0, 2.0, 2.0]}
  - {link: RL_toe, mass_scale: 2.0, inertia_scale: [0.6452968891793921, 0.6452968891793921, 0.6452968891793921]}
  - {link: FR_upper, mass_scale: 2.0, inertia_scale: [2.0, 2.0, 2.0]}
  - {link: FL_upper, mass_scale: 2.0, inertia_scale: [0.1, 0.1, 0.1]}
  - {link: RR_upper, mass_scale: 2.0, inertia_scale: [2.0, 2.0, 2.0]}
  - {link: RL_upper, mass_scale: 2.0, inertia_scale: [2.0, 2.0, 2.0]}
substeps: 13
start_frame: com             # COM at (0, 0, base_height): resetBasePositionAndOrientation
blow_up_speed: 100.0
control_latency: 0.03658753314619131  # 0.001 * dynamic_param control_latency, etgrl env layer only
