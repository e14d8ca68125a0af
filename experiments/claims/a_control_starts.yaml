# Issue 26, block a's control: the fixed-FTG arm of
# experiments/claims/a_no_anneal.yaml, with its training resets drawn from
# the held-out start distribution (env.training_starts, the evaluation's
# default StartNoise: 0.05 rad on the joints, 0.1 rad of heading, 0.1 m/s
# and 0.1 rad/s on the base; drawn from the environments' seeds, never the
# held-out stream). In every other block only EEPPO's ES ever sees
# perturbed starts; this arm shows whether that exposure, and not the
# generator's evolution, is what separates the arms. Everything else as
# block a.
name: claims_a_control_starts
archive: docs/results/claims/a_control_starts
algorithms: [ppo_fixed_ftg]
seeds: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
total_steps: 1000000
num_envs: 8
parallel_jobs: 2
eval_every: 50000
checkpoint_every: 100000
env:
  reward:
    kind: etg
    scale: 5.0
  training_starts:
    joint: 0.05
    yaw: 0.1
    linear_velocity: 0.1
    angular_velocity: 0.1
ppo:
  hidden: [256, 256]
  num_steps: 512
  minibatch_size: 512
  update_epochs: 5
  init_log_std: -0.5
  anneal_lr: false
ftg: {}
es:
  population: 20
  episode_steps: 300
  threads: 1
es_schedule:
  every_steps: 100000
  iterations: 3
  final_ppo_steps: 50000
