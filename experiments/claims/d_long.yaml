# Issue 26, block d: the paper's budget. EEPPO and the fixed FTG at the
# paper's 8 M learner steps, seeds 1-4; SAC at 1 M (2.5x the paper's SAC
# convergence point, as docs/results/sweep_long/), seeds 2-3 (its seed 1 is
# sweep_long's sac/seed1, the same settings). Otherwise as
# experiments/sweep_long.yaml (the sweep's world, reward and held-out
# starts, evaluations every 100 k steps, the learning rate annealed over
# the whole 8 M), with issue 26's protocol: no ES phase in the last 50 k
# learner steps. sweep_long's EEPPO seed 1 does not count here: its last ES
# phase comes just before its final evaluation.
# Jobs (run in this order, two at a time):
#   eeppo/seed1 ppo_fixed_ftg/seed1 eeppo/seed2 ppo_fixed_ftg/seed2
#   sac/seed2 sac/seed3 eeppo/seed3 ppo_fixed_ftg/seed3 eeppo/seed4
#   ppo_fixed_ftg/seed4   (sac/seed1 and sac/seed4 are not part of the block)
name: claims_d_long
archive: docs/results/claims/d_long
algorithms: [eeppo, ppo_fixed_ftg, sac]
seeds: [1, 2, 3, 4]
total_steps: 8000000
budgets:
  sac: 1000000
num_envs: 8
parallel_jobs: 2
eval_every: 100000
checkpoint_every: 100000
env:
  reward:
    kind: etg
    scale: 5.0
ppo:
  hidden: [256, 256]
  num_steps: 512
  minibatch_size: 512
  update_epochs: 5
  init_log_std: -0.5
sac: {}
ftg: {}
es:
  population: 20
  episode_steps: 300
  threads: 1
es_schedule:
  every_steps: 100000
  iterations: 3
  final_ppo_steps: 50000
