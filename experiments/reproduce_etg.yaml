# As experiments/reproduce.yaml, with ETG-RL's shaped reward (x5), the variant
# the public code trains on (the paper's formula is reproduce.yaml's).
name: reproduce_etg
algorithms: [eeppo]
seeds: [0]
total_steps: 1500000
num_envs: 8
parallel_jobs: 1
eval_every: 50000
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
ftg: {}
es:
  population: 20
  episode_steps: 300
  threads: 1
es_schedule:
  every_steps: 100000
  iterations: 3
