name: claims_c_etg_es
results: results
archive: docs/results/claims/c_etg_es
algorithms:
- eeppo
seeds:
- 1
- 2
- 3
- 4
- 5
- 6
- 7
- 8
- 9
- 10
total_steps: 1000000
num_envs: 8
parallel_jobs: 2
eval_every: 50000
checkpoint_every: 100000
env:
  sim:
    robot: assets/a1/robot.yaml
    urdf: assets/a1/a1.urdf
    engine:
      time_step: 0.002
      gravity:
      - 0.0
      - 0.0
      - -10.0
      solver_iterations: 23
      erp: 0.2
      contact_erp: 0.08
      friction_erp: 0.2
      global_cfm: 0.0
      split_impulse: true
      split_impulse_penetration_threshold: -0.03999999910593033
      linear_slop: 0.00001
      warmstarting_factor: 0.1
      restitution_velocity_threshold: 0.20000000298023224
      least_squares_residual_threshold: 1e-7
      contact_breaking_threshold: 0.02
      broadphase_margin: 0.0
      cone_friction: false
    import:
      self_collision: false
      inertia_from_file: false
      implicit_cylinder: false
      cylinder_hull_segments: 32
      collision_margin: 0.001
      linear_damping: 0.0
      angular_damping: 0.0
      max_applied_impulse: 1000.0
      max_coordinate_velocity: 100.0
      disabled_motor_rows: true
      broadphase_self_pairs: true
    ground:
      shape: plane
      lateral_friction: 5.0
      size:
      - 200.0
      - 200.0
      - 10.0
    motor:
      kp:
      - 80.0
      - 80.0
      - 80.0
      - 80.0
      - 80.0
      - 80.0
      - 80.0
      - 80.0
      - 80.0
      - 80.0
      - 80.0
      - 80.0
      kd:
      - 1.0
      - 2.0
      - 2.0
      - 1.0
      - 2.0
      - 2.0
      - 1.0
      - 2.0
      - 2.0
      - 1.0
      - 2.0
      - 2.0
      torque_limit: 33.5
    foot_lateral_friction: 1.0
    link_dynamics: []
    substeps: 13
    base_height: 0.28
    start_frame: com
    initial_pose:
    - 0.0
    - 0.9
    - -1.8
    - 0.0
    - 0.9
    - -1.8
    - 0.0
    - 0.9
    - -1.8
    - 0.0
    - 0.9
    - -1.8
    blow_up_speed: 100.0
    control_latency: 0.002
  layer: gaitlab
  episode_steps: 600
  residual_bound: 0.3
  observation: etg
  reward:
    kind: etg
    base_velocity: 1.0
    feet_velocity: 0.2
    posture: 0.3
    collision: 0.1
    lost_contact: 0.1
    energy: 0.1
    termination: 1.0
    desired_speed: 0.6
    scale: 5.0
  termination:
    max_tilt_deg: 60.0
    min_foot_depth: 0.1
    foot_above_base: true
    max_abs_yaw: null
    stuck_window: 0
    stuck_std: 0.0002
  initial_joint_noise: 0.0
ppo:
  hidden:
  - 256
  - 256
  activation: tanh
  learning_rate: 0.0003
  anneal_lr: true
  num_steps: 512
  gamma: 0.99
  gae_lambda: 0.95
  update_epochs: 5
  minibatch_size: 512
  clip_coef: 0.2
  clip_vloss: true
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  norm_adv: true
  normalize_obs: true
  obs_clip: 10.0
  normalize_rewards: true
  init_log_std: -0.5
  adam_eps: 0.00001
sac:
  hidden:
  - 256
  - 256
  activation: relu
  learning_rate: 0.0003
  gamma: 0.99
  tau: 0.005
  alpha: 0.2
  auto_alpha: false
  batch_size: 256
  buffer_size: 1000000
  learning_starts: 10000
  updates_per_step: 1.0
  log_std_min: -20.0
  log_std_max: 2.0
ftg:
  oscillator: sine
  amplitude: 0.2
  phase_shift: 1.5707963267948966
  phase_offset: 0.0
  period: 0.5
  kernels: 20
  sigma_sq: 0.04
  centres: even
  key_points:
  - - 0.0
    - -0.01
  - - -0.05
    - -0.005
  - - -0.07500000000000001
    - 0.06
  - - 0.0
    - 0.1
  - - 0.07500000000000001
    - 0.06
  - - 0.05
    - -0.005
  key_times:
  - 0.35
  - 0.0
  - 0.05
  - 0.1
  - 0.15
  - 0.2
  fit: etg_descent
  ridge: 1e-10
  nominal_feet:
  - - 0.18
    - -0.15
    - -0.23
  - - 0.18
    - 0.148
    - -0.23
  - - -0.18
    - -0.14
    - -0.23
  - - -0.18
    - 0.135
    - -0.23
  com_offset:
  - 0.012731
  - 0.002186
  - 0.000515
  control_dt: 0.026
es:
  method: best
  population: 50
  sigma: 0.02
  sigma_decay: 0.99
  sigma_min: 0.005
  pibb_h: 10.0
  episode_steps: 300
  threads: 1
  starts: 1
es_schedule:
  every_steps: 100000
  iterations: 3
  start_steps: 0
  final_ppo_steps: 50000
evaluation:
  episodes: 20
  seed: 0
  start:
    joint: 0.05
    yaw: 0.1
    linear_velocity: 0.1
    angular_velocity: 0.1
  nominal: true
  min_speed: 0.5
