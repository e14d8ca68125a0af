#!/usr/bin/env python3
"""SB3's PPO end to end on two environments of the paper's MDP, in one run:
gaitlab's (`gaitlab.make()`, Rust) and MetaGym's real A1GymEnv (pybullet
and numpy, as ETG-RL's train.py builds it). What differs is the
environment alone: the same PPO (SB3's defaults, 256 x 256 networks, one
environment, seed 0), the same steps, the same torch threads, each
measured in turn and the pair repeated; the ratio is gaitlab's steps per
second over MetaGym's in the same repeat.

Both MDPs: 49 observations, 12 actions in [-1, 1] scaled by 0.3 (gaitlab's
residual bound, train.py's act_bound), a generator on (gaitlab's fixed FTG;
MetaGym's ETG wrapper with zero weights, its default without an ETG file:
the feet at its nominal points), 600-step episodes (MetaGym's own
termination ends them earlier; the episode counts are reported, since a
reset costs more than a step). Also the bare environments: random actions,
no learner, steps per second.

    pip install ./python stable-baselines3 metagym    # torch comes with SB3
    python3 tests/sb3/env_bench.py --steps 8192 --repeats 2 --out docs/bench/sb3_env.md

Benchmark dependency only (never in CI): torch and SB3.
"""
import argparse
import contextlib
import io
import json
import os
import platform
import resource
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "metagym"))

import gymnasium  # noqa: E402
import numpy as np  # noqa: E402
import torch  # noqa: E402

import gaitlab  # noqa: E402
from metagym_env import TRAIN_SENSORS, make_env  # noqa: E402

ACT_BOUND = 0.3
EPISODE_STEPS = 600


class MetaGymA1(gymnasium.Env):
    """MetaGym's A1GymEnv (gym 0.26's four-value step) as a gymnasium env."""

    def __init__(self):
        self.env = make_env("default", sensor_mode=dict(TRAIN_SENSORS), normal=1, ETG=1)
        self.observation_space = gymnasium.spaces.Box(-np.inf, np.inf, (49,), np.float64)
        self.action_space = gymnasium.spaces.Box(-1.0, 1.0, (12,), np.float64)
        self.steps = 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.steps = 0
        with contextlib.redirect_stdout(io.StringIO()):
            obs, _ = self.env.reset()
        return np.asarray(obs, dtype=np.float64), {}

    def step(self, action):
        self.steps += 1
        with contextlib.redirect_stdout(io.StringIO()):
            obs, reward, done, _ = self.env.step(np.asarray(action) * ACT_BOUND)
        return (np.asarray(obs, dtype=np.float64), float(reward), bool(done),
                self.steps >= EPISODE_STEPS, {})


def make(kind):
    if kind == "gaitlab":
        return gaitlab.make(episode_steps=EPISODE_STEPS)
    return MetaGymA1()


def cpu():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def bare(kind, steps):
    """Random actions, no learner: steps/s and episodes."""
    env = make(kind)
    rng = np.random.default_rng(0)
    env.reset(seed=0)
    episodes, t0, c0 = 0, time.perf_counter(), cpu()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(rng.uniform(-1, 1, 12))
        if terminated or truncated:
            episodes += 1
            env.reset()
    wall = time.perf_counter() - t0
    return {"steps": steps, "wall_s": wall, "cpu_s": cpu() - c0, "episodes": episodes,
            "steps_per_s": steps / wall}


def sb3(kind, steps):
    """SB3's PPO for `steps` environment steps: steps/s and episodes."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.monitor import Monitor

    env = Monitor(make(kind))
    model = PPO("MlpPolicy", env, seed=0, verbose=0, n_steps=2048,
                policy_kwargs=dict(net_arch=dict(pi=[256, 256], vf=[256, 256])))
    t0, c0 = time.perf_counter(), cpu()
    model.learn(total_timesteps=steps)
    wall = time.perf_counter() - t0
    return {"steps": steps, "wall_s": wall, "cpu_s": cpu() - c0,
            "episodes": len(env.get_episode_lengths()), "steps_per_s": steps / wall}


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.machine()


def report(results, args):
    lines = [
        "# SB3's PPO on gaitlab's env and on MetaGym's env",
        "",
        f"Made by `python3 tests/sb3/env_bench.py --steps {args.steps} --bare-steps {args.bare_steps} "
        f"--repeats {args.repeats} --threads {args.threads}` on {cpu_model()}, "
        f"{os.cpu_count()} cores; torch {torch.__version__} with {args.threads} thread(s), "
        f"stable-baselines3 {__import__('stable_baselines3').__version__}, "
        f"gymnasium {gymnasium.__version__}. Same PPO, same steps, same threads; each repeat "
        "measures both environments in turn, and the ratio is gaitlab's steps/s over MetaGym's "
        "in that repeat. Episodes: how many ended (MetaGym's termination ends its earlier, and a "
        "reset costs more than a step).",
        "",
        "| repeat | what | gaitlab steps/s | MetaGym steps/s | ratio | gaitlab episodes | MetaGym episodes |",
        "|---:|---|---:|---:|---:|---:|---:|",
    ]
    for r in results:
        g, m = r["gaitlab"], r["metagym"]
        lines.append(f"| {r['repeat']} | {r['what']} | {g['steps_per_s']:.0f} | {m['steps_per_s']:.0f} | "
                     f"{g['steps_per_s'] / m['steps_per_s']:.2f}x | {g['episodes']} | {m['episodes']} |")
    lines += ["", "Median over the repeats of each repeat's ratio:", ""]
    for what in dict.fromkeys(r["what"] for r in results):
        ratios = sorted(r["gaitlab"]["steps_per_s"] / r["metagym"]["steps_per_s"]
                        for r in results if r["what"] == what)
        lines.append(f"- {what}: {ratios[len(ratios) // 2]:.2f}x (range {ratios[0]:.2f}x to {ratios[-1]:.2f}x)")
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=8192, help="SB3 PPO steps per environment and repeat")
    ap.add_argument("--bare-steps", type=int, default=3000, help="random-action steps")
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--threads", type=int, default=1, help="torch threads")
    ap.add_argument("--out", help="Markdown report (the JSON lines go to stdout)")
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    results = []
    for repeat in range(1, args.repeats + 1):
        for what, fn, steps in (("bare env, random actions", bare, args.bare_steps),
                                ("SB3 PPO, end to end", sb3, args.steps)):
            row = {"repeat": repeat, "what": what}
            for kind in ("gaitlab", "metagym"):
                row[kind] = fn(kind, steps)
                print(f"repeat {repeat}, {what}, {kind}: {row[kind]['steps_per_s']:.0f} steps/s",
                      file=sys.stderr, flush=True)
            results.append(row)
            print(json.dumps(row), flush=True)
    if args.out:
        tmp = args.out + ".tmp"
        with open(tmp, "w") as f:
            f.write(report(results, args))
        os.replace(tmp, args.out)


if __name__ == "__main__":
    main()
