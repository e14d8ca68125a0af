#!/usr/bin/env python3
"""The MetaGym side of `gaitlab crosscheck --metagym`.

Drives MetaGym's real A1 environment (`metagym.quadrupedal`, the environment
of ETG-RL, on which the paper's numbers stand), installed from the package
index and used as it is: nothing here patches or copies it. Python 3.10+
needs `collections.Sequence`, which metagym imports; it is aliased to
`collections.abc.Sequence` before the import.

Sim layer: joint targets go through `LocomotionGymEnv.step` (13 substeps of
motion_imitation's PD), after `LocomotionGymEnv.reset`; one CSV row per
control step with the columns of `gaitlab sim`.

    python3 tests/metagym/metagym_env.py --world default --targets T.csv --out O.csv
    python3 tests/metagym/metagym_env.py --world etgrl_train --targets T.csv --out O.csv

Env layer: policy actions in [-1, 1] go through A1GymEnv with the ETG wrapper
on, as ETG-RL's train.py steps it (`env.step(action * act_bound)`), with the
ETG weights of a JSON file ({"w": 3 x 20, "b": 3}, handed to A1GymEnv as its
ETG_path npz) and train.py's sensors (normal=1). The env resets when it says
done or after --episode-steps steps; one CSV row per reset and per step:
episode, step, done, reward, the 49 observations, base pose, joints and
the step's joint targets.

    python3 tests/metagym/metagym_env.py --layer env --world default \
        --actions A.csv --etg W.json --episode-steps 600 --out O.csv

Worlds: `default` is A1GymEnv as ETG-RL builds it with MetaGym's default
dynamics (dynamic_param = {}); `etgrl_train` passes ETG-RL train.py's fixed
dynamic_param (tests/metagym/etgrl_train_dynamic_param.json).
"""
import argparse
import collections
import collections.abc
import contextlib
import io
import json
import os
import sys

collections.Sequence = collections.abc.Sequence  # metagym predates Python 3.10

import numpy as np  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
# The CSV formats are the pybullet replay's (and `gaitlab sim`'s).
sys.path.insert(0, os.path.join(HERE, "..", "pybullet"))
from replay import header, read_targets, write_atomic  # noqa: E402


def dynamic_param(world):
    if world == "default":
        return {}
    if world == "etgrl_train":
        with open(os.path.join(HERE, "etgrl_train_dynamic_param.json")) as f:
            d = json.load(f)["dynamic_param"]
        return {k: (np.array(v) if isinstance(v, list) else v) for k, v in d.items()}
    sys.exit(f"error: unknown world '{world}' (default, etgrl_train)")


def make_env(world, **kwargs):
    """A1GymEnv as ETG-RL's train.py builds it (ETG off unless kwargs turn it
    on: the sim layer drives joint targets), quietly: metagym prints its
    sensor modes."""
    with contextlib.redirect_stdout(io.StringIO()):
        import warnings
        warnings.filterwarnings("ignore")
        from metagym.quadrupedal.envs.gym_envs.a1_gym_env import A1GymEnv
        env = A1GymEnv(task="plane", dynamic_param=dynamic_param(world), **kwargs)
    return env


def locomotion_env(env):
    """The LocomotionGymEnv under the wrappers."""
    e = env
    for _ in range(20):
        if type(e).__name__ == "LocomotionGymEnv":
            return e
        e = getattr(e, "_env", None) or getattr(e, "_gym_env", None) or getattr(e, "env")
    sys.exit("error: no LocomotionGymEnv under A1GymEnv")


def row(loco):
    """The state after a control step, read straight from pybullet."""
    pb = loco._pybullet_client
    robot = loco._robot
    rid = robot.quadruped
    ground = loco.get_ground()
    pos, orn = pb.getBasePositionAndOrientation(rid)
    rpy = pb.getEulerFromQuaternion(orn)
    lin, ang = pb.getBaseVelocity(rid)
    states = pb.getJointStates(rid, robot._motor_id_list)
    touching = set(cp[3] for cp in pb.getContactPoints(bodyA=rid, bodyB=ground))
    feet = pb.getLinkStates(rid, robot._foot_link_ids, computeLinkVelocity=1,
                            computeForwardKinematics=1)
    values = [robot.GetTimeSinceReset(), *pos, *rpy, *lin, *ang]
    values += [s[0] for s in states] + [s[1] for s in states]
    values += [1.0 if f in touching else 0.0 for f in robot._foot_link_ids]
    for f in feet:
        values += list(f[0])
    return values


def sim_layer(world, targets, out):
    env = make_env(world)
    loco = locomotion_env(env)
    with contextlib.redirect_stdout(io.StringIO()):
        loco.reset()
    lines = [",".join(header())]
    for t in targets:
        loco.step(np.array(t))
        lines.append(",".join(f"{v:.17e}" for v in row(loco)))
    write_atomic(out, "\n".join(lines) + "\n")


# train.py's sensors: base displacement, IMU, motor angles and their rates,
# foot contacts, the ETG signal; its RNN option is "None" (no stacking).
TRAIN_SENSORS = {"dis": 1, "motor": 1, "imu": 1, "contact": 1, "footpose": 0, "ETG": 1,
                 "ETG_obs": 0, "dynamic_vec": 0, "force_vec": 0, "noise": 0}
ACT_BOUND = 0.3  # train.py --act_bound


def env_header():
    return (["episode", "step", "done", "reward"] + [f"o{i}" for i in range(49)]
            + ["x", "y", "z", "roll", "pitch", "yaw"] + [f"q{i}" for i in range(12)]
            + [f"target{i}" for i in range(12)])


def env_row(loco, episode, step, done, reward, obs, targets):
    """`targets`: the joint targets of the step (TrajectoryGeneratorWrapperEnv's
    real_action), NaN on a reset row."""
    pb = loco._pybullet_client
    rid = loco._robot.quadruped
    pos, orn = pb.getBasePositionAndOrientation(rid)
    q = [s[0] for s in pb.getJointStates(rid, loco._robot._motor_id_list)]
    return [episode, step, 1.0 if done else 0.0, reward, *obs, *pos, *pb.getEulerFromQuaternion(orn), *q,
            *targets]


def env_layer(world, actions, etg_json, episode_steps, out, tmpdir):
    with open(etg_json) as f:
        etg = json.load(f)
    etg_path = os.path.join(tmpdir, "etg_weights.npz")
    np.savez(etg_path, w=np.array(etg["w"], dtype=float), b=np.array(etg["b"], dtype=float))
    env = make_env(world, sensor_mode=dict(TRAIN_SENSORS), normal=1, ETG=1, ETG_path=etg_path)
    loco = locomotion_env(env)
    lines = [",".join(env_header())]

    def emit(values):
        lines.append(",".join(f"{v:.17e}" for v in values))

    episode, step = 0, 0
    with contextlib.redirect_stdout(io.StringIO()):
        obs, _ = env.reset()
    no_targets = [float("nan")] * 12
    emit(env_row(loco, episode, step, False, 0.0, obs, no_targets))
    for a in actions:
        with contextlib.redirect_stdout(io.StringIO()):
            obs, reward, done, info = env.step(np.array(a) * ACT_BOUND)
        step += 1
        emit(env_row(loco, episode, step, done, reward, obs, info["real_action"]))
        if done or step >= episode_steps:
            episode, step = episode + 1, 0
            with contextlib.redirect_stdout(io.StringIO()):
                obs, _ = env.reset()
            emit(env_row(loco, episode, step, False, 0.0, obs, no_targets))
    write_atomic(out, "\n".join(lines) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--world", default="default", help="default | etgrl_train")
    ap.add_argument("--layer", default="sim", help="sim (joint targets) | env (policy actions, ETG on)")
    ap.add_argument("--targets", help="sim layer: joint targets CSV, 12 columns in motor order")
    ap.add_argument("--actions", help="env layer: policy actions CSV, 12 columns in [-1, 1]")
    ap.add_argument("--etg", help="env layer: ETG weights JSON {w: 3 x 20, b: 3}")
    ap.add_argument("--episode-steps", type=int, default=600, help="env layer: reset after this many steps")
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    if args.layer == "sim":
        if not args.targets:
            sys.exit("error: the sim layer needs --targets")
        sim_layer(args.world, read_targets(args.targets), args.out)
    elif args.layer == "env":
        if not (args.actions and args.etg):
            sys.exit("error: the env layer needs --actions and --etg")
        import tempfile
        with tempfile.TemporaryDirectory() as tmp:
            env_layer(args.world, read_targets(args.actions), args.etg, args.episode_steps, args.out, tmp)
    else:
        sys.exit(f"error: unknown layer '{args.layer}' (sim, env)")


if __name__ == "__main__":
    main()
