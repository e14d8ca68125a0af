# Issue 14's sweep: the paper's claims tested on enough seeds. MetaGym's A1
# world (the default), ETG-RL's shaped reward x5 (the reward under which
# EEPPO matched the paper's speed and Table 1, docs/results/metagym_world/),
# the paper's termination (a fall only), one protocol for every arm: 20
# held-out starts every 50 k learner steps and at the end (the same starts
# for every job). The PPO family runs 1 M learner steps, SAC and SAC-ETG
# 0.4 M (the paper's SAC convergence point) at one update per step, as the
# paper. Seeds 1-20 are listed; the runs committed under docs/results/sweep/
# name the jobs that finished (REPRODUCTION.md gives the job order).
name: sweep
# Each finished job's compact results go here, to be committed; a machine
# without results/ takes the finished jobs from here.
archive: docs/results/sweep
algorithms: [ppo, ppo_fixed_ftg, eeppo, eeppo_reuse, sac, sac_etg]
seeds: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20]
total_steps: 1000000
budgets:
  sac: 400000
  sac_etg: 400000
num_envs: 8
parallel_jobs: 2
eval_every: 50000
checkpoint_every: 100000
env:
  reward:
    kind: etg
    scale: 5.0
# PPO as experiments/reproduce_etg.yaml (reproduce.yaml's cheaper updates:
# 5 epochs of 512-sample minibatches).
ppo:
  hidden: [256, 256]
  num_steps: 512
  minibatch_size: 512
  update_epochs: 5
  init_log_std: -0.5
# ETG-RL's SAC (256 x 256, 1e4 random steps, batch 256, one update per step).
sac: {}
ftg: {}
# A lighter ES schedule than ETG-RL's (every 1e5 learner steps, 3 iterations
# of 20 samples on 300-step episodes), as reproduce_etg.yaml.
es:
  population: 20
  episode_steps: 300
  threads: 1
es_schedule:
  every_steps: 100000
  iterations: 3
