# The smoke-sized run the tests use (tests/experiment.rs): EEPPO and SAC on
# one seed, a few thousand steps, small networks; it exercises every output
# (tables, figures, a GIF) in seconds and learns nothing. The README's main
# job is experiments/quick.yaml.
name: smoke
algorithms: [eeppo, sac]
seeds: [0]
total_steps: 4096
num_envs: 2
parallel_jobs: 2
eval_every: 2048
checkpoint_every: 2048
env:
  episode_steps: 200
ppo:
  hidden: [64, 64]
  num_steps: 256
  minibatch_size: 256
  update_epochs: 2
sac:
  hidden: [64, 64]
  learning_starts: 1000
  buffer_size: 10000
es:
  population: 4
  episode_steps: 100
es_schedule:
  every_steps: 2048
  iterations: 1
evaluation:
  episodes: 3
