# The README's main job: the shortest EEPPO run here that trots from unseen
# starts. EEPPO on the paper's eq. 5-8 reward in MetaGym's world, 300 k
# learner steps, the settings of experiments/sweep_paper.yaml, seed 3: it is
# that sweep's job eeppo/seed3 (the same numbers), whose final policy
# succeeds from all 20 held-out starts at about 1.1 m/s
# (docs/results/sweep_paper/eeppo/seed3/final.json). The seed was chosen
# because it trots: a demonstration, not an estimate; how often a seed
# trots is in REPRODUCTION.md. One job alone on the machine uses every core.
name: quick
algorithms: [eeppo]
seeds: [3]
total_steps: 300000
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
