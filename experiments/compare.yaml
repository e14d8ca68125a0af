# The paper's central claim on a 2-core budget: does the FTG with ES raise
# the probability that PPO learns a gait? ppo, ppo_fixed_ftg, eeppo and
# eeppo_reuse (the ES winner's episode joins the next PPO update), four
# seeds each (1-4), 300 k learner steps, the settings of reproduce.yaml, one
# protocol for every arm: the default evaluation (20 held-out starts, the
# same for every job) and the paper's termination (a fall only).
name: compare
algorithms: [ppo, ppo_fixed_ftg, eeppo, eeppo_reuse]
seeds: [1, 2, 3, 4]
total_steps: 300000
num_envs: 8
parallel_jobs: 2
eval_every: 50000
checkpoint_every: 100000
env:
  reward:
    kind: paper
ppo:
  hidden: [256, 256]
  num_steps: 512
  minibatch_size: 512
  update_epochs: 5
  init_log_std: -0.5
ftg: {}
es:
  population: 20
  episode_steps: 300
  threads: 1
es_schedule:
  every_steps: 100000
  iterations: 3
