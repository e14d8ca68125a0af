# Issue 26, block f, the control of f_refit.yaml's staleness measurement:
# the same jobs with the ES's placebo (es_schedule.apply: false: the ES
# runs and scores as in f_refit, PPO keeps the prior generator), so that
# every refit follows a phase that moved nothing. f_refit's table splits
# its refits by whether the phase moved the generator, but the sweep's ES
# adopts a sample in almost every phase (2 seeds of 5 have an unmoved
# phase at all); here each of 9 phases per seed is one. The jobs are
# f_refit's to the first phase (learner step 102 400) bit for bit, so the
# first refit is paired: the same critic and policy, PPO's same loss
# before it, the generator moved (f_refit) or not (here). Seeds 1-5
# (f_refit's first five, the pairs; 5 the fewest for which an exact
# sign-flip test can reach 0.0625).
name: claims_f_refit_placebo
archive: docs/results/claims/f_refit_placebo
algorithms: [eeppo]
seeds: [1, 2, 3, 4, 5]
total_steps: 1000000
num_envs: 8
parallel_jobs: 2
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
  final_ppo_steps: 50000
  refit_critic: 4
  apply: false
