# Issue 26, block a: does the ES help once PPO's learning rate is not
# annealed away? experiments/sweep.yaml's world, reward (ETG-RL's x5),
# termination, held-out protocol and ES schedule, EEPPO against the fixed
# FTG at 1 M learner steps, seeds 1-10, with two changes:
# - ppo.anneal_lr: false (the sweep anneals to 0 over 1 M, leaving 31 % of
#   the rate at 700 k, before the paper's 1.6 M convergence point);
# - issue 26's protocol: no ES phase in the last 50 k learner steps
#   (es_schedule.final_ppo_steps), so the final evaluation follows PPO
#   updates under the final generator, not an ES phase.
name: claims_a_no_anneal
archive: docs/results/claims/a_no_anneal
algorithms: [eeppo, ppo_fixed_ftg]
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
  anneal_lr: false
ftg: {}
es:
  population: 20
  episode_steps: 300
  threads: 1
es_schedule:
  every_steps: 100000
  iterations: 3
  final_ppo_steps: 50000
