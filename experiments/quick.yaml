# The README's main job: the shortest EEPPO run here whose policy trots
# from unseen starts. EEPPO as in experiments/sweep_es_starts.yaml
# (MetaGym's world, ETG-RL's shaped reward x5, the paper's termination,
# 1 M learner steps, the ES scoring each candidate on 4 starts of its own
# stream), seed 2: it is that block's job eeppo/seed2 (the same numbers),
# whose final policy trots from all 20 held-out starts
# (docs/results/sweep_es_starts/eeppo/seed2/final.json, trot_success_rate
# 1.0; its footfalls in docs/results/sweep_es_starts/figures/footfalls/).
# The seed was chosen because it trots: a demonstration, not an estimate;
# how often a seed trots is in REPRODUCTION.md. One job alone on the
# machine uses every core.
name: quick
algorithms: [eeppo]
seeds: [2]
total_steps: 1000000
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
sac: {}
ftg: {}
es:
  population: 20
  episode_steps: 300
  threads: 1
  starts: 4
es_schedule:
  every_steps: 100000
  iterations: 3
