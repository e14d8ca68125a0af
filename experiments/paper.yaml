# The paper's experiment (Li et al., sec. 2.2-2.3): EEPPO and SAC, 8 M
# learner steps, 5 seeds, on ETG-RL's simulation (0.002 s x 13 substeps,
# 23 solver iterations, ground friction 5, PD kp 80 kd 1/2/2, torque clip
# 33.5 N m), 600-step episodes, the eq. 5-8 reward. The paper gives no PPO
# hyperparameters: CleanRL's, with the paper-sized 256 x 256 networks. SAC:
# ETG-RL's. ES: the paper's 50 samples per iteration, ETG-RL's schedule
# (every 5e4 steps, 10 iterations). Far beyond one 2-core machine in a day:
# run it on a cluster (`--emit slurm`) or pick jobs with `--job`.
name: paper
algorithms: [eeppo, sac]
seeds: [0, 1, 2, 3, 4]
total_steps: 8000000
num_envs: 8
parallel_jobs: 2
eval_every: 50000
checkpoint_every: 100000
env:
  episode_steps: 600
  residual_bound: 0.3
  observation: etg
  reward:
    kind: paper
    scale: 1.0
ppo:
  hidden: [256, 256]
  activation: tanh
  learning_rate: 0.0003
  num_steps: 1024
  minibatch_size: 256
  update_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
sac:
  hidden: [256, 256]
  learning_rate: 0.0003
  gamma: 0.99
  tau: 0.005
  alpha: 0.2
  batch_size: 256
  buffer_size: 1000000
  learning_starts: 10000
  updates_per_step: 1.0
ftg: {}
es:
  method: best
  population: 50
  sigma: 0.02
  episode_steps: 600
es_schedule:
  every_steps: 50000
  iterations: 10
