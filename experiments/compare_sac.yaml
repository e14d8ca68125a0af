# The paper's baseline on a 2-core budget: SAC without the FTG (ETG-RL's
# settings), two seeds, 120 k steps at a quarter update per environment step
# (SAC's 256 x 256 updates run at ~48/s on one core here).
name: compare_sac
algorithms: [sac]
seeds: [0, 1]
total_steps: 120000
num_envs: 8
parallel_jobs: 1
eval_every: 20000
checkpoint_every: 40000
env:
  reward:
    kind: paper
sac:
  hidden: [256, 256]
  learning_starts: 10000
  updates_per_step: 0.25
  buffer_size: 1000000
