"""Stable-Baselines3 + pybullet training throughput on the paper's MDP, the
side-by-side reference of `gaitlab bench train --sb3 tests/sb3/train.py`.

The environment is the paper's A1 in pybullet as tests/pybullet/replay.py
builds it from gaitlab's settings file (the cross-checked world: same URDF,
engine settings, PD and substeps), with the paper's 49-D observation and
eq. 5-8 reward computed every control step exactly as replay.py's
`--bench-env` does, joint targets = initial pose + 0.3 action, a fall
(|roll| or |pitch| > 0.8 rad, base below 0.15 m) ending the episode, 600
steps at most; a reset puts the robot back at the origin in the initial
pose (no world rebuild). What is measured is training throughput, so the
MDP only has to cost what the paper's costs.

Learners with SB3's own defaults except where the comparison fixes them:
PPO with 2 environments (DummyVecEnv) x 2048 steps, 10 epochs, minibatch 64,
separate 256 x 256 tanh actor and critic; SAC with 1 environment, batch 256,
one gradient step per environment step, 256 x 256 ReLU, 1000 random warm-up
steps. torch on the CPU with `--threads` threads.

Prints one JSON line per learner: steps, wall seconds, process CPU seconds
(every thread of the process).

Benchmark dependency only (never in CI or in gaitlab):
    pip install torch stable-baselines3 gymnasium pybullet==3.2.7 pyyaml "numpy<2"
"""
import argparse
import json
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "pybullet"))

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
import pybullet as pb  # noqa: E402
import torch  # noqa: E402
from replay import Robot, load_settings, paper_observation_reward  # noqa: E402


class PaperEnv(gym.Env):
    """The paper's MDP on pybullet (see the module docstring)."""

    def __init__(self, settings, episode_steps=600):
        self.settings = settings
        self.episode_steps = episode_steps
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (49,), np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (12,), np.float32)
        self.robot = Robot(settings)
        self.c = self.robot.client
        self.n_links = pb.getNumJoints(self.robot.id, physicsClientId=self.c)
        self.pose = list(settings["initial_pose"])
        self.t = 0

    def reset(self, seed=None, options=None):
        super().reset(seed=seed)
        r, c = self.robot, self.c
        pb.resetBasePositionAndOrientation(r.id, [0, 0, self.settings["base_height"]], [0, 0, 0, 1],
                                           physicsClientId=c)
        pb.resetBaseVelocity(r.id, [0, 0, 0], [0, 0, 0], physicsClientId=c)
        for j, q in zip(r.motors, self.pose):
            pb.resetJointState(r.id, j, q, 0.0, physicsClientId=c)
        self.t = 0
        obs, _, _ = self.observe(0.0)
        return obs, {}

    def observe(self, energy):
        obs, reward, fell = paper_observation_reward(self.robot, self.n_links, energy)
        return np.asarray(obs, dtype=np.float32), reward, fell

    def step(self, action):
        a = np.clip(action, -1.0, 1.0)
        targets = [q + 0.3 * float(x) for q, x in zip(self.pose, a)]
        dt = self.settings["engine"]["time_step"]
        energy = 0.0
        for _ in range(self.settings["substeps"]):
            tau, states = self.robot.paper_pd(targets)
            energy += abs(sum(t * s[1] for t, s in zip(tau, states))) * dt
            pb.stepSimulation(physicsClientId=self.c)
        self.t += 1
        obs, reward, fell = self.observe(energy)
        return obs, reward, fell, self.t >= self.episode_steps, {}


def timed(fn):
    wall, cpu = time.perf_counter(), time.process_time()
    fn()
    return time.perf_counter() - wall, time.process_time() - cpu


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--settings", required=True, help="gaitlab's sim settings (YAML)")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--ppo-steps", type=int, default=8192)
    ap.add_argument("--sac-steps", type=int, default=3500)
    ap.add_argument("--sac-warmup", type=int, default=1000)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    from stable_baselines3 import PPO, SAC
    from stable_baselines3.common.vec_env import DummyVecEnv
    settings = load_settings(args.settings)

    envs = DummyVecEnv([lambda: PaperEnv(settings) for _ in range(2)])
    ppo = PPO("MlpPolicy", envs, n_steps=2048, batch_size=64, n_epochs=10, device="cpu", seed=0,
              policy_kwargs=dict(net_arch=dict(pi=[256, 256], vf=[256, 256]),
                                 activation_fn=torch.nn.Tanh))
    wall, cpu = timed(lambda: ppo.learn(total_timesteps=args.ppo_steps))
    print(json.dumps({"learner": "ppo", "threads": args.threads, "steps": args.ppo_steps,
                      "wall_s": wall, "cpu_s": cpu}), flush=True)

    sac = SAC("MlpPolicy", PaperEnv(settings), batch_size=256, learning_starts=args.sac_warmup,
              train_freq=1, gradient_steps=1, buffer_size=1_000_000, device="cpu", seed=0,
              policy_kwargs=dict(net_arch=[256, 256]))
    wall, cpu = timed(lambda: sac.learn(total_timesteps=args.sac_steps))
    print(json.dumps({"learner": "sac", "threads": args.threads, "steps": args.sac_steps,
                      "wall_s": wall, "cpu_s": cpu}), flush=True)
    import stable_baselines3
    import pybullet
    print(json.dumps({"versions": f"stable-baselines3 {stable_baselines3.__version__}, "
                                  f"torch {torch.__version__}, pybullet API {pybullet.getAPIVersion()}"}),
          flush=True)


if __name__ == "__main__":
    main()
