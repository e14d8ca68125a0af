# The paper's world (experiments/sim/metagym.yaml) in MuJoCo 2.2.2, Debian's
# libmujoco: the second engine. The robot is the same URDF and robot spec,
# written as MJCF from gaitlab's parsed model (src/sim/mujoco/mjcf.rs) with
# the masses and principal inertias Bullet's import gives it (pybullet's
# rule: from the collision shapes' bounding box); gaitlab's PD runs every
# 2 ms substep, 13 substeps a control step, its torque applied through one
# motor actuator per joint (gear 1, no control limit: the PD clips).
#
# Shared with the Bullet world, meaning the same in both: engine.time_step,
# engine.gravity, the ground's shape and friction, the foot friction, the
# link dynamics, substeps, the start, the latency.
#
# Bullet settings with no MuJoCo equivalent, and what this world does:
# - solver iterations (23 PGS sweeps), erp, contact_erp, friction_erp,
#   global_cfm, split impulse and its threshold, linear_slop,
#   warmstarting_factor, restitution threshold, least-squares threshold:
#   Bullet's velocity-impulse solver has no counterpart in MuJoCo's convex
#   optimisation. Contacts are soft through solref/solimp instead, left at
#   MuJoCo's defaults: the second engine is a test, not a fit.
# - contact_breaking_threshold and collision_margin: MuJoCo creates a
#   contact at penetration (margin 0, its default).
# - cylinder_hull_segments / implicit_cylinder: MuJoCo's cylinders are
#   exact; Bullet's are 32-sided convex hulls (the A1's and Aliengo's
#   colliders are boxes, spheres and cylinders).
# - linear_damping, angular_damping (0 in this world, as MetaGym's): MuJoCo
#   has no per-body velocity damping.
# - max_applied_impulse, max_coordinate_velocity, disabled_motor_rows,
#   broadphase_self_pairs: no equivalent (MuJoCo has no velocity clamp, no
#   motor rows, and no self-collision here: robot geoms meet only the
#   ground).
# - URDF joint friction: Bullet's import does not apply it; frictionloss 0.
# - Friction: Bullet multiplies the two colliders' frictions (ground 5 x
#   foot 1); MuJoCo takes the larger. `friction_combination: product` keeps
#   Bullet's coefficient with one explicit contact pair per robot geom.
# - cone_friction false (Bullet's pyramid, two friction rows) is MuJoCo's
#   pyramidal cone, its default.
# - Soft reset: Bullet keeps cached contact manifolds; MuJoCo keeps the
#   solver's warm start (qacc_warmstart), dropped where Bullet's are.
profile: metagym
mujoco:
  integrator: euler           # MuJoCo euler (semi-implicit, as Bullet)
  cone: pyramidal             # MuJoCo pyramidal; MetaGym: pyramid (enableConeFriction=0)
  solver: newton              # MuJoCo newton
  iterations: 100             # MuJoCo 100
  tolerance: 1.0e-8           # MuJoCo 1e-8
  noslip_iterations: 0        # MuJoCo 0
  impratio: 1.0               # MuJoCo 1
  contact_solref: [0.02, 1.0]                    # MuJoCo [0.02, 1]
  contact_solimp: [0.9, 0.95, 0.001, 0.5, 2.0]   # MuJoCo [0.9, 0.95, 0.001, 0.5, 2]
  condim: 3                   # MuJoCo 3: sliding friction only (Bullet: no rolling or spinning friction)
  margin: 0.0                 # MuJoCo 0
  friction_combination: product   # MuJoCo max; Bullet's product (ground 5 x link)
  limit_solref: [0.02, 1.0]                      # MuJoCo [0.02, 1]
  limit_solimp: [0.9, 0.95, 0.001, 0.5, 2.0]     # MuJoCo [0.9, 0.95, 0.001, 0.5, 2]
  armature: 0.0               # MuJoCo 0 (Bullet has none)
