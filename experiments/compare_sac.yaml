# The paper's baseline on a 2-core budget: SAC without the FTG (ETG-RL's
# settings), two seeds, 120 k steps at one update per environment step, as
# the paper (the hand-written learners run a 256 x 256 update at ~74/s on
# one core here, docs/bench/learners.md; the committed
# docs/results/gaitlab_v1/compare_sac was run at 0.25 updates per step with
# the candle learners, as its stored experiment.yaml says).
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
  updates_per_step: 1.0
  buffer_size: 1000000
