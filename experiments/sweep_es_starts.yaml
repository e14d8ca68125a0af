# Issue 14's ES ablation: EEPPO exactly as in experiments/sweep.yaml (the
# MetaGym world, ETG-RL's shaped reward x5, 1 M learner steps, the same
# held-out protocol and starts), except that the ES scores every candidate
# and the current generator on 4 starts of its own stream (their mean
# return) instead of one. In the sweep, EEPPO's key points drift 8-16 cm
# from the prior over 30 ES iterations and no seed learns a gait while the
# fixed FTG's do; if single-start selection is the cause, this arm should
# close the gap (REPRODUCTION.md, "Why EEPPO falls behind the fixed FTG").
name: sweep_es_starts
# Each finished job's compact results go here, to be committed; a machine
# without results/ takes the finished jobs from here.
archive: docs/results/sweep_es_starts
algorithms: [eeppo]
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
  starts: 4
es_schedule:
  every_steps: 100000
  iterations: 3
