# The README's main job: EEPPO and SAC, two seeds, a tiny budget. Finishes in
# a few minutes on two cores and produces every output (tables, figures, a
# GIF); far too short to learn a gait. See experiments/paper.yaml for the
# paper's settings.
name: quick
algorithms: [eeppo, sac]
seeds: [0, 1]
total_steps: 16384
num_envs: 4
parallel_jobs: 2
eval_every: 4096
checkpoint_every: 8192
env:
  episode_steps: 600
ppo:
  hidden: [256, 256]
  num_steps: 256
  minibatch_size: 256
  update_epochs: 5
sac:
  hidden: [64, 64]
  learning_starts: 2000
  updates_per_step: 1.0
  buffer_size: 100000
ftg: {}
es:
  population: 10
  episode_steps: 300
es_schedule:
  every_steps: 8192
  iterations: 1
# 5 held-out starts per evaluation (the protocol's default is 20) keep the
# main job within minutes.
evaluation:
  episodes: 5
