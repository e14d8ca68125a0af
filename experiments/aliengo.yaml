# EEPPO on a second robot: Unitree's Aliengo (assets/aliengo/robot.yaml),
# in the paper's world (MetaGym's, profile metagym) with the paper's reward
# (eq. 5-8), at the eq. 5-8 sweep's settings (experiments/sweep_paper.yaml)
# but for three things: the robot, the FTG's key points scaled to the
# Aliengo's 1.25x longer legs (ETG-RL's step 0.05, foot height 0.1 and
# penetration 0.01 m times 1.25), and three seeds. The FTG's nominal feet
# and the base COM come from the robot's spec and URDF.
#
#     cargo run --release -- experiment experiments/aliengo.yaml
name: aliengo
archive: docs/results/aliengo
algorithms: [eeppo, ppo_fixed_ftg]
seeds: [1, 2, 3]
total_steps: 300000
num_envs: 8
parallel_jobs: 2
eval_every: 50000
checkpoint_every: 100000
env:
  sim:
    profile: metagym
    robot: assets/aliengo/robot.yaml
  reward:
    kind: paper
ppo:
  hidden: [256, 256]
  num_steps: 512
  minibatch_size: 512
  update_epochs: 5
  init_log_std: -0.5
ftg:
  # prior_key_points(0.0625, 0.125, 0.0125): ETG-RL's curve x 1.25.
  key_points:
    - [0.0, -0.0125]
    - [-0.0625, -0.00625]
    - [-0.09375, 0.075]
    - [0.0, 0.125]
    - [0.09375, 0.075]
    - [0.0625, -0.00625]
es:
  population: 20
  episode_steps: 300
  threads: 1
es_schedule:
  every_steps: 100000
  iterations: 3
