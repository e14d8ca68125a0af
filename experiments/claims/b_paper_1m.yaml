# Issue 26, block b: the paper's eq. 5-8 reward as printed at 1 M learner
# steps (experiments/sweep_paper.yaml ran 300 k), EEPPO against the fixed
# FTG, seeds 1-10; otherwise as sweep_paper.yaml (MetaGym's world, a fall
# only ends an episode, 20 held-out starts every 50 k steps, PPO's learning
# rate annealed as CleanRL's default), with issue 26's protocol: no ES phase
# in the last 50 k learner steps.
name: claims_b_paper_1m
archive: docs/results/claims/b_paper_1m
algorithms: [eeppo, ppo_fixed_ftg]
seeds: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
total_steps: 1000000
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
  final_ppo_steps: 50000
