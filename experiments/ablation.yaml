# The paper's central claim, that the FTG with ES raises the probability that
# PPO learns a gait: PPO alone, PPO with the fixed default FTG, EEPPO, and
# ETG-RL's SAC with FTG and ES, 5 seeds each, 2 M learner steps.
name: ablation
algorithms: [ppo, ppo_fixed_ftg, eeppo, sac_etg]
seeds: [0, 1, 2, 3, 4]
total_steps: 2000000
num_envs: 8
parallel_jobs: 2
eval_every: 50000
checkpoint_every: 100000
ppo:
  hidden: [256, 256]
  num_steps: 1024
  minibatch_size: 256
  update_epochs: 10
sac:
  hidden: [256, 256]
ftg: {}
es:
  population: 50
  episode_steps: 600
es_schedule:
  every_steps: 50000
  iterations: 10
