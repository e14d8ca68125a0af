# Issue 27's other direction, evaluated: the final policies of a run trained
# in the MuJoCo world (experiments/sweep_mujoco.yaml) in that world and back
# in the paper's Bullet world, on the same held-out starts:
# `gaitlab sensitivity docs/results/sweep_mujoco --file experiments/sensitivity_mujoco.yaml`
# (sim_to_sim.md sets the two side by side).
starts: 20
variants:
  - name: trained
    about: the world the policies were trained in (MetaGym's, in MuJoCo)
  - name: engine_bullet
    about: the same world in Bullet, MetaGym's engine settings (the paper's world)
    env: {sim: {mujoco: null}}
comparisons:
  - [ppo_fixed_ftg, sac]
