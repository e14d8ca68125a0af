# Issue 14's second block: the paper's eq. 5-8 reward as printed, the PPO
# family without and with the FTG and with the ES, 300 k learner steps,
# seeds 1-10; otherwise as experiments/sweep.yaml (the MetaGym world, a fall
# only ends an episode, 20 held-out starts every 50 k steps).
name: sweep_paper
archive: docs/results/sweep_paper
algorithms: [ppo, ppo_fixed_ftg, eeppo]
seeds: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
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
