# Issue 14's one-at-a-time sensitivity of the final policies, without
# retraining: `gaitlab sensitivity docs/results/sweep`. Each variant is laid
# over the environment a job was trained in (the MetaGym world, the paper's
# fall-only termination, for the sweep); the first is that environment
# itself, so its rows repeat the jobs' final held-out evaluations.
starts: 20
variants:
  - name: trained
    about: the world and rules the policies were trained in
  - name: world_gaitlab_v1
    about: gaitlab's first world (box ground, cone friction, gravity -9.81, damping 0.04)
    env: {sim: gaitlab_v1}
  - name: world_etgrl_train
    about: ETG-RL train.py's world (MetaGym's with its fixed dynamics randomisation)
    env: {sim: etgrl_train}
  - name: gravity_9.81
    about: gravity -9.81 instead of MetaGym's -10
    env: {sim: {engine: {gravity: [0.0, 0.0, -9.81]}}}
  - name: ground_friction_0.9
    about: the ground's lateral friction at pybullet's plane default 0.9 instead of MetaGym's 5
    env: {sim: {ground: {lateral_friction: 0.9}}}
  - name: foot_friction_0.5
    about: foot lateral friction 0.5 instead of 1
    env: {sim: {foot_lateral_friction: 0.5}}
  - name: solver_iterations_50
    about: pybullet's default 50 solver iterations instead of MetaGym's 23
    env: {sim: {engine: {solver_iterations: 50}}}
  - name: start_height_0.32
    about: the base starts 4 cm higher (0.32 m instead of 0.28 m)
    env: {sim: {base_height: 0.32}}
  - name: engine_mujoco
    about: the same world in MuJoCo 2.2.2 instead of Bullet (experiments/sim/mujoco.yaml's engine settings; sim_to_sim.md sets it beside `trained`)
    env: {sim: {engine: mujoco}}
  - name: termination_etgrl
    about: ETG-RL's termination (heading limit |yaw| > 0.6 and the stuck rule) instead of a fall only
    env: {termination: {max_abs_yaw: 0.6, stuck_window: 10, stuck_std: 0.0002}}
comparisons:
  - [eeppo, ppo]
  - [eeppo, ppo_fixed_ftg]
  - [eeppo_reuse, eeppo]
  - [eeppo, sac]
