#!/usr/bin/env python3
"""Stable-Baselines3's PPO trained on gaitlab's environment.

    python3 -m pip install ./python stable-baselines3    # torch comes with SB3
    python3 python/examples/sb3_ppo.py --steps 100000 --out runs/sb3_ppo

`gaitlab.make()` is the README's world: the paper's A1 MDP in gaitlab's
Rust env (MetaGym's world, the 49-D observation, the residual actions on
top of the paper's fixed generator, eq. 5-8's reward, 600-step episodes).
SB3 sees a plain `gymnasium.Env`. PPO keeps SB3's defaults except the
paper's 256 x 256 networks and a fixed seed. Every `--log-every` steps one
line goes to the terminal and to OUT/progress.csv: steps, wall seconds,
the mean return and length of the episodes finished since the last line.
At the end the model is saved (OUT/ppo.zip), and the deterministic policy
and the untrained one each run one episode from the nominal start;
OUT/summary.json holds both returns and distances.
"""
import argparse
import json
import os
import time

import gaitlab
import numpy as np
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.monitor import Monitor


class Progress(BaseCallback):
    """Episode returns, to the terminal and to a CSV file."""

    def __init__(self, path, every):
        super().__init__()
        self.path, self.every = path, every
        self.returns, self.lengths = [], []
        self.start = time.time()
        self.next = every
        with open(path, "w") as f:
            f.write("steps,wall_s,episodes,mean_return,mean_length\n")

    def _on_step(self):
        for info in self.locals["infos"]:
            if "episode" in info:
                self.returns.append(info["episode"]["r"])
                self.lengths.append(info["episode"]["l"])
        if self.num_timesteps >= self.next:
            self.next += self.every
            n = len(self.returns)
            r = float(np.mean(self.returns)) if n else float("nan")
            length = float(np.mean(self.lengths)) if n else float("nan")
            wall = time.time() - self.start
            line = f"{self.num_timesteps},{wall:.1f},{n},{r:.2f},{length:.1f}"
            print(f"steps {self.num_timesteps}  {wall:.0f} s  episodes {n}  "
                  f"mean return {r:.1f}  mean length {length:.0f}", flush=True)
            with open(self.path, "a") as f:
                f.write(line + "\n")
            self.returns, self.lengths = [], []
        return True


def episode(env, act):
    """One episode from the nominal start: its return and distance (m)."""
    obs, _ = env.reset(seed=0)
    x0 = env.unwrapped.base_position()[0]
    total, done = 0.0, False
    while not done:
        obs, reward, terminated, truncated, _ = env.step(act(obs))
        total += reward
        done = terminated or truncated
    return total, env.unwrapped.base_position()[0] - x0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=100_000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--log-every", type=int, default=10_000)
    ap.add_argument("--out", default="runs/sb3_ppo")
    ap.add_argument("--threads", type=int, default=1, help="torch threads")
    args = ap.parse_args()
    import torch
    torch.set_num_threads(args.threads)
    os.makedirs(args.out, exist_ok=True)
    env = Monitor(gaitlab.make())
    model = PPO("MlpPolicy", env, seed=args.seed, verbose=0,
                policy_kwargs=dict(net_arch=dict(pi=[256, 256], vf=[256, 256])))
    untrained = episode(env, lambda o: model.predict(o, deterministic=True)[0])
    t0 = time.time()
    model.learn(total_timesteps=args.steps, callback=Progress(os.path.join(args.out, "progress.csv"),
                                                              args.log_every))
    wall = time.time() - t0
    model.save(os.path.join(args.out, "ppo.zip"))
    trained = episode(env, lambda o: model.predict(o, deterministic=True)[0])
    summary = {"steps": args.steps, "seed": args.seed, "threads": args.threads, "wall_s": round(wall, 1),
               "untrained": {"return": untrained[0], "distance_m": untrained[1]},
               "trained": {"return": trained[0], "distance_m": trained[1]}}
    with open(os.path.join(args.out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=2)
    print(json.dumps(summary))


if __name__ == "__main__":
    main()
