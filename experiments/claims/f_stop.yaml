# Issue 26, block f (the mechanism): EEPPO at experiments/sweep.yaml's
# settings (MetaGym's world, ETG-RL's reward x5, 1 M learner steps, the
# annealed learning rate, the ES every 100 k steps), seeds 1-10, with
# issue 26's protocol (no ES phase in the last 50 k learner steps) and
# the ES stops once the policy walks: no ES phase after a held-out
# evaluation with at least half of the starts succeeding
# (es_schedule.stop_at_success: 0.5).
# Compared with the sweep's eeppo and ppo_fixed_ftg seeds (the fixed-FTG
# arm is EEPPO's exact placebo: an ES whose generator PPO never gets
# learns bit for bit what it learns, tests/experiment.rs).
name: claims_f_stop
archive: docs/results/claims/f_stop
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
  stop_at_success: 0.5
