# MetaGym's A1GymEnv world as ETG-RL builds it, default dynamics
# (metagym 0.1.1, metagym/quadrupedal: LocomotionGymEnv.reset and
# motion_imitation's A1). The world the paper's numbers come from; the
# default of the experiment files. Every field and pybullet's default is
# documented in src/sim/engine.rs and src/robot/quadruped.rs; values that differ
# from pybullet's default say where MetaGym sets them. Read by
# `gaitlab sim --settings`, the experiment files and tests/pybullet/replay.py;
# checked against MetaGym's real env by `gaitlab crosscheck --metagym`.
# The robot (urdf, motor, base_height, initial_pose) is the robot spec's
# (`robot`, the A1's assets/a1/robot.yaml by default), so this world takes
# any robot.
robot: assets/a1/robot.yaml
engine:
  time_step: 0.002            # pybullet 1/240
  gravity: [0.0, 0.0, -10.0]  # LocomotionGymEnv.reset: setGravity(0, 0, -10)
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
foot_lateral_friction: 1.0   # SetFootFriction(1) at every reset
link_dynamics: []           # reset restores the URDF's masses and inertias
substeps: 13
start_frame: com             # COM at (0, 0, base_height): resetBasePositionAndOrientation
blow_up_speed: 100.0
control_latency: 0.002  # A1's sensor latency (a1.py control_latency), etgrl env layer only
