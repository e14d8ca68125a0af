# Issue 14, item 2: one long run per main arm toward the paper's budget
# (8 M steps, the paper's Fig. 3), resumed from checkpoints. EEPPO and SAC
# exactly as in experiments/sweep.yaml (MetaGym's world, ETG-RL's shaped
# reward x5, the paper's termination, the same 20 held-out starts), seed 1,
# except the budgets: EEPPO the paper's 8 M learner steps (its learning
# rate anneals over the 8 M, so this is not the sweep's 1 M run continued);
# SAC 1 M, 2.5x the paper's SAC convergence point, sized to finish within
# one session here (about 14 min per 100 k steps beside another job; 8 M
# SAC steps would be about a core-day and a half). SAC's learning rates do
# not anneal, so a longer run shares this one's first 1 M steps.
# Evaluations every 100 k steps instead of 50 k (fewer, over a longer run).
name: sweep_long
# Each finished job's compact results go here, to be committed; a machine
# without results/ takes the finished jobs from here.
archive: docs/results/sweep_long
algorithms: [eeppo, sac]
seeds: [1]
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
# PPO as experiments/sweep.yaml.
ppo:
  hidden: [256, 256]
  num_steps: 512
  minibatch_size: 512
  update_epochs: 5
  init_log_std: -0.5
# ETG-RL's SAC (256 x 256, 1e4 random steps, batch 256, one update per step).
sac: {}
ftg: {}
# The sweep's ES schedule (every 1e5 learner steps, 3 iterations of 20
# samples on 300-step episodes), kept over the whole run (ETG-RL runs its
# ES every 5e4 RL steps, with no end).
es:
  population: 20
  episode_steps: 300
  threads: 1
es_schedule:
  every_steps: 100000
  iterations: 3
