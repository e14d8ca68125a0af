# Issue 26, block f (the mechanism): EEPPO at experiments/sweep.yaml's
# settings (MetaGym's world, ETG-RL's reward x5, 1 M learner steps, the
# annealed learning rate, the ES every 100 k steps), seeds 1-10, with
# issue 26's protocol (no ES phase in the last 50 k learner steps) and
# the critic refitted after every ES phase, before PPO resumes: 4 rollouts
# of 512 steps on the 8 environments (16 384 environment steps, not
# learner steps) with the current policy under the new generator, each
# followed by PPO's 5 value-only passes (es_schedule.refit_critic: 4). The
# ES is the sweep's, so this tests the stale critic itself: if the loss
# after a phase is the critic's values of the old generator, the refit
# removes it; if it is the policy's mismatch with the new generator, it
# does not. critic_refit.csv logs the value loss over each refit's first
# and last pass.
# Compared with the sweep's eeppo and ppo_fixed_ftg seeds (the fixed-FTG
# arm is EEPPO's exact placebo: an ES whose generator PPO never gets
# learns bit for bit what it learns, tests/experiment.rs).
name: claims_f_refit
archive: docs/results/claims/f_refit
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
  refit_critic: 4
