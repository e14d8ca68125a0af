#!/usr/bin/env python3
"""A gaitlab policy played in MetaGym's real A1GymEnv (`gaitlab transfer`'s
MetaGym side).

The policy is the archive `gaitlab export` writes (policy.npz), computed by
python/gaitlab/policy.py (numpy only, no gaitlab import). The env is
A1GymEnv as ETG-RL's train.py builds it, used as it is (nothing patched):
MetaGym's default dynamics, train.py's sensors with normal=1, its reward,
its termination (`RewardShaping.terminate`), its reset (which takes one
zero-action step).

The generator. MetaGym's ETG wrapper has its CPG fixed (phases -pi/2 and 0,
amplitude 0.2, period 0.5 s, centres at h T / (H - 0.9)) and loads only
the output weights and bias; a gaitlab generator with other centres or
phase (the paper's: even centres, phase 0) cannot be handed to it. So the
wrapper is off (ETG=0) and this script does what the wrapper does, with the
policy's own generator: the observation gets the generator's joint offsets,
scaled by the wrapper's own ETG_mean and ETG_std (read from MetaGym's
ObservationWrapper), and the action sent is the residual (clip(a) times
the residual bound) plus the generator offsets of the step before, computed
at MetaGym's time since reset, as ETGWrapper.step does. One difference is
left: MetaGym's reset takes its zero-action step inside `reset`, before
the script can add the generator's first offsets (with the wrapper on, that
step carries them). A policy without a generator gets zero offsets, as in
gaitlab.

Starts: MetaGym's reset takes a heading (`yaw=`), and nothing else; each
line of --yaws is one episode from that heading. An episode ends when
MetaGym says done or after --episode-steps steps.

One CSV row per reset (step 0) and per step: episode, step, t, done, reward, base position,
quaternion (x y z w), roll pitch yaw, angular velocity (world), foot
positions (world, FR FL RR RL), foot contacts; all read from pybullet.

    python3 tests/metagym/play.py --policy policy.npz --yaws Y.csv --out O.csv
"""
import argparse
import contextlib
import io
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "..", "python", "gaitlab"))
from metagym_env import TRAIN_SENSORS, locomotion_env, make_env  # noqa: E402
from policy import Policy  # noqa: E402  (numpy only)

import numpy as np  # noqa: E402

sys.path.insert(0, os.path.join(HERE, "..", "pybullet"))
from replay import write_atomic  # noqa: E402


def header():
    h = ["episode", "step", "t", "done", "reward", "x", "y", "z", "qx", "qy", "qz", "qw",
         "roll", "pitch", "yaw", "wx", "wy", "wz"]
    h += [f"foot{f}_{a}" for f in range(4) for a in "xyz"]
    return h + [f"contact{f}" for f in range(4)]


def state_row(loco):
    pb = loco._pybullet_client
    robot = loco._robot
    rid = robot.quadruped
    pos, orn = pb.getBasePositionAndOrientation(rid)
    _, ang = pb.getBaseVelocity(rid)
    touching = set(cp[3] for cp in pb.getContactPoints(bodyA=rid, bodyB=loco.get_ground()))
    feet = pb.getLinkStates(rid, robot._foot_link_ids, computeForwardKinematics=1)
    values = [*pos, *orn, *pb.getEulerFromQuaternion(orn), *ang]
    for f in feet:
        values += list(f[0])
    return values + [1.0 if f in touching else 0.0 for f in robot._foot_link_ids]


def observation_wrapper(env):
    e = env
    for _ in range(20):
        if type(e).__name__ == "ObservationWrapper":
            return e
        e = getattr(e, "_env", None) or getattr(e, "env")
    sys.exit("error: no ObservationWrapper under A1GymEnv")


def play(policy, yaws, episode_steps, world):
    sensors = dict(TRAIN_SENSORS)
    sensors["ETG"] = 0  # the wrapper is off; the generator's slice is added here
    env = make_env(world, sensor_mode=sensors, normal=1, ETG=0)
    loco = locomotion_env(env)
    wrapper = observation_wrapper(env)
    bound = policy.meta["residual_bound"]
    rows = []
    for episode, yaw in enumerate(yaws):
        with contextlib.redirect_stdout(io.StringIO()):
            obs = env.reset(yaw=float(yaw))
        obs = obs[0] if isinstance(obs, tuple) else obs
        # ETGWrapper.reset: the offsets at the time since reset.
        offsets = policy.ftg_offsets(loco._robot.GetTimeSinceReset())
        rows.append([episode, 0, loco._robot.GetTimeSinceReset(), 0.0, 0.0, *state_row(loco)])
        for step in range(1, episode_steps + 1):
            full = np.concatenate([np.asarray(obs, dtype=float),
                                   (offsets - wrapper.ETG_mean) / wrapper.ETG_std])
            residual = np.clip(policy.action(full), -1.0, 1.0) * bound
            action = residual + offsets
            # ETGWrapper.step: the next offsets at the time before the step.
            offsets = policy.ftg_offsets(loco._robot.GetTimeSinceReset())
            with contextlib.redirect_stdout(io.StringIO()):
                obs, reward, done, _ = env.step(action)
            t = loco._robot.GetTimeSinceReset()
            rows.append([episode, step, t, 1.0 if done else 0.0, reward, *state_row(loco)])
            if done:
                break
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--policy", required=True, help="policy.npz from `gaitlab export`")
    ap.add_argument("--yaws", required=True, help="one start heading (rad) a line")
    ap.add_argument("--episode-steps", type=int, default=600)
    ap.add_argument("--world", default="default", help="default | etgrl_train")
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    policy = Policy(args.policy)
    if policy.meta["obs_dim"] != 49 or policy.meta["action_dim"] != 12:
        sys.exit(f"error: {args.policy}: MetaGym's A1 takes 49 observations and 12 actions, "
                 f"the policy {policy.meta['obs_dim']} and {policy.meta['action_dim']}")
    with open(args.yaws) as f:
        yaws = [float(line) for line in f if line.strip()]
    rows = play(policy, yaws, args.episode_steps, args.world)
    lines = [",".join(header())] + [",".join(f"{v:.17e}" for v in r) for r in rows]
    write_atomic(args.out, "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
