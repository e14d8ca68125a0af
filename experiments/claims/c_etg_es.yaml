# Issue 26, block c: the ETG-faithful ES. EEPPO as in block a's sweep
# settings (experiments/sweep.yaml: MetaGym's world, ETG-RL's reward x5,
# the paper's termination, the held-out protocol, PPO's learning rate
# annealed as the sweep), 1 M learner steps, seeds 1-10, except the
# generator and the ES: the weights fitted by ETG-RL's descent
# (ftg.fit: etg_descent, not ridge) and the paper's population of 50
# samples per iteration (es.population; the sweep's 20 was a lighter
# schedule). With issue 26's protocol: no ES phase in the last 50 k
# learner steps. Compare with the sweep's eeppo and ppo_fixed_ftg arms
# (the same world and reward; the sweep's last ES phase precedes its final
# evaluation, so compare the 950 k evaluations too).
name: claims_c_etg_es
archive: docs/results/claims/c_etg_es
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
ftg:
  fit: etg_descent
es:
  population: 50
  episode_steps: 300
  threads: 1
es_schedule:
  every_steps: 100000
  iterations: 3
  final_ppo_steps: 50000
