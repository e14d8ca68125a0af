# The paper's simulation (ETG-RL / MetaGym values; see src/robot/a1.rs and
# src/sim/engine.rs for every field and pybullet's default). Read by
# `gaitlab sim --settings` and by tests/pybullet/replay.py.
urdf: assets/a1/a1.urdf
engine:
  time_step: 0.002            # pybullet 1/240
  gravity: [0.0, 0.0, -9.81]  # ETG-RL -10
  solver_iterations: 23       # pybullet 50; ETG-RL int(300/13)
  erp: 0.2
  contact_erp: 0.08
  friction_erp: 0.2
  global_cfm: 0.0
  split_impulse: true
  split_impulse_penetration_threshold: -0.04
  linear_slop: 1.0e-5
  warmstarting_factor: 0.1
  restitution_velocity_threshold: 0.2
  least_squares_residual_threshold: 1.0e-7
  contact_breaking_threshold: 0.02
  broadphase_margin: 0.0
import:
  self_collision: false
  inertia_from_file: false
  implicit_cylinder: false
  cylinder_hull_segments: 32
  collision_margin: 0.001
  linear_damping: 0.04
  angular_damping: 0.04
  max_applied_impulse: 1000.0
  max_coordinate_velocity: 100.0
  disabled_motor_rows: true
  broadphase_self_pairs: true
ground:
  lateral_friction: 5.0       # plane.urdf 1; MetaGym 5
  size: [200.0, 200.0, 10.0]
motor:
  kp: [80, 80, 80, 80, 80, 80, 80, 80, 80, 80, 80, 80]
  kd: [1, 2, 2, 1, 2, 2, 1, 2, 2, 1, 2, 2]
  torque_limit: 33.5
foot_lateral_friction: 1.0
substeps: 13
base_height: 0.28
initial_pose: [0.0, 0.9, -1.8, 0.0, 0.9, -1.8, 0.0, 0.9, -1.8, 0.0, 0.9, -1.8]
blow_up_speed: 100.0
