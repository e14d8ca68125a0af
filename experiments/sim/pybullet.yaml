# Plain pybullet: every engine, import and ground value at pybullet's own
# default (those Bullet holds in single precision widened to f64), and only
# what the paper's code sets by hand: time step 0.002, 23 solver iterations,
# gravity (0, 0, -10), ground friction 5, foot friction 1, on pybullet's
# plane.urdf with the URDF frame at the start height. gaitlab's defaults
# are these values; `gaitlab crosscheck` runs this profile against pybullet,
# whose side sets only those few values (tests/pybullet/replay.py).
# The robot (urdf, motor, base_height, initial_pose) is the robot spec's
# (`robot`, the A1's assets/a1/robot.yaml by default), so this world takes
# any robot.
robot: assets/a1/robot.yaml
engine:
  time_step: 0.002            # set: pybullet's is 1/240
  gravity: [0.0, 0.0, -10.0]  # set: pybullet's is 0 until setGravity
  solver_iterations: 23       # set: pybullet's is 50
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
  cone_friction: true         # pybullet's default
import:
  self_collision: false
  inertia_from_file: false
  implicit_cylinder: false
  cylinder_hull_segments: 32
  collision_margin: 0.001
  linear_damping: 0.03999999910593033   # 0.04f, pybullet's
  angular_damping: 0.03999999910593033  # 0.04f, pybullet's
  max_applied_impulse: 1000.0
  max_coordinate_velocity: 100.0
  disabled_motor_rows: true
  broadphase_self_pairs: true
ground:
  shape: box                  # plane.urdf
  lateral_friction: 5.0       # set (plane.urdf: 1)
  size: [200.0, 200.0, 10.0]
foot_lateral_friction: 1.0   # set (URDF default 0.5)
link_dynamics: []
substeps: 13
start_frame: urdf            # loadURDF's position
blow_up_speed: 100.0
control_latency: 0.002  # not a pybullet setting: the etgrl env layer's sensor latency
