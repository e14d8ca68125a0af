# Issue 8's measurement on a 2-core machine: EEPPO on the paper's eq. 5-8
# reward, one seed per core, a 1.5 M-step budget, with a lighter ES schedule
# than the paper's (every 1e5 steps, 3 iterations of 20 samples on 300-step
# episodes) and cheaper PPO updates (5 epochs of 512-sample minibatches).
name: reproduce
algorithms: [eeppo]
seeds: [0]
total_steps: 1500000
num_envs: 8
parallel_jobs: 1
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
