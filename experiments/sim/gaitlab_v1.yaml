# gaitlab's first world (the default until the MetaGym world replaced it),
# kept as a named profile so that earlier results can be rerun: ETG-RL's
# time step, solver iterations and frictions on pybullet's box ground
# (plane.urdf), gravity -9.81, cone friction, damping 0.04 written as a
# double (pybullet holds 0.04f), the URDF frame at the start height. Not
# MetaGym's world: see experiments/sim/metagym.yaml for that. pybullet
# cannot reproduce it without setting values the paper's code never sets,
# so tests/pybullet/replay.py refuses it.
# The robot (urdf, motor, base_height, initial_pose) is the robot spec's
# (`robot`, the A1's assets/a1/robot.yaml by default), so this world takes
# any robot.
robot: assets/a1/robot.yaml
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
  cone_friction: true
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
  shape: box
  lateral_friction: 5.0       # plane.urdf 1; MetaGym 5
  size: [200.0, 200.0, 10.0]
foot_lateral_friction: 1.0
link_dynamics: []
substeps: 13
start_frame: urdf
blow_up_speed: 100.0
control_latency: 0.002  # not used by the gaitlab env layer
