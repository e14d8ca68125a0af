# Issue 27's other direction: the sweep's fixed-FTG PPO and SAC trained in
# the MuJoCo world (experiments/sim/mujoco.yaml: MetaGym's world, MuJoCo's
# engine), every other setting the sweep's (experiments/sweep.yaml), seeds
# 1-3. Their final policies are then evaluated back in Bullet
# (`gaitlab sensitivity docs/results/sweep_mujoco --file
# experiments/sensitivity_mujoco.yaml`): does a gait learned in MuJoCo
# transfer to the paper's world?
name: sweep_mujoco
# Each finished job's compact results go here, to be committed; a machine
# without results/ takes the finished jobs from here.
archive: docs/results/sweep_mujoco
algorithms: [ppo_fixed_ftg, sac]
seeds: [1, 2, 3]
total_steps: 1000000
budgets:
  sac: 400000
num_envs: 8
parallel_jobs: 2
eval_every: 50000
checkpoint_every: 100000
env:
  sim: mujoco
  reward:
    kind: etg
    scale: 5.0
# PPO as experiments/reproduce_etg.yaml (reproduce.yaml's cheaper updates:
# 5 epochs of 512-sample minibatches).
ppo:
  hidden: [256, 256]
  num_steps: 512
  minibatch_size: 512
  update_epochs: 5
  init_log_std: -0.5
# ETG-RL's SAC (256 x 256, 1e4 random steps, batch 256, one update per step).
sac: {}
ftg: {}
# A lighter ES schedule than ETG-RL's (every 1e5 learner steps, 3 iterations
# of 20 samples on 300-step episodes), as reproduce_etg.yaml.
es:
  population: 20
  episode_steps: 300
  threads: 1
es_schedule:
  every_steps: 100000
  iterations: 3
