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


def make_env(world):
    """A1GymEnv as ETG-RL's train.py builds it (ETG off here: the sim layer
    drives joint targets), quietly: metagym prints its sensor modes."""
    with contextlib.redirect_stdout(io.StringIO()):
        import warnings
        warnings.filterwarnings("ignore")
        from metagym.quadrupedal.envs.gym_envs.a1_gym_env import A1GymEnv
        env = A1GymEnv(task="plane", dynamic_param=dynamic_param(world))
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


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--world", default="default", help="default | etgrl_train")
    ap.add_argument("--targets", required=True, help="joint targets CSV, 12 columns in motor order")
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    sim_layer(args.world, read_targets(args.targets), args.out)


if __name__ == "__main__":
    main()
