#!/usr/bin/env python3
"""The MuJoCo side of gaitlab's cross-check: MuJoCo's official Python
bindings (pip `mujoco`) on the model gaitlab's MuJoCo world compiled.

Loads the MJCF that `gaitlab sim --write-mjcf` (or `gaitlab crosscheck`)
writes, starts the robot as gaitlab's settings file says (the joints at
`initial_pose`, the base's centre of mass at `base_height` for
`start_frame: com`), applies the PD torque in Python every substep through
the model's motors, replays a targets CSV (or limp, zero torque) and writes
the CSV columns of `gaitlab sim`. The readouts are MuJoCo's own: after
mj_kinematics, mj_comPos and mj_comVel (qpos restored after them), the base's inertial frame (xipos,
ximat as a quaternion by mju_mat2Quat) and its velocity
(mj_objectVelocity), the feet's body frames (xpos), and the contacts of the
last mj_step.

    python3 tests/mujoco/replay.py --settings S.yaml --mjcf M.xml --targets T.csv --out O.csv
    python3 tests/mujoco/replay.py --settings S.yaml --mjcf M.xml --limp 300 --out O.csv
    python3 tests/mujoco/replay.py --version      # the bindings' and the library's versions
    python3 tests/mujoco/replay.py --defaults     # MuJoCo's own defaults of the settings gaitlab names
"""
import argparse
import json
import math
import os
import sys

import importlib.util

import mujoco
import numpy as np
import yaml

# The CSV columns, the targets reader, atomic writes and the YAML 1.2
# float rule are the pybullet side's (tests/pybullet/replay.py), shared as
# tests/metagym/ shares them.
_spec = importlib.util.spec_from_file_location(
    "pybullet_replay", os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "pybullet", "replay.py"))
_pybullet_replay = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_pybullet_replay)
Yaml12Loader = _pybullet_replay.Yaml12Loader
header, read_targets, write_atomic = (
    _pybullet_replay.header, _pybullet_replay.read_targets, _pybullet_replay.write_atomic)


def rpy(q):
    """Roll, pitch, yaw of a quaternion x, y, z, w: pybullet's
    getEulerFromQuaternion, the formula gaitlab's rows use."""
    x, y, z, w = q
    sqx, sqy, sqz, squ = x * x, y * y, z * z, w * w
    sarg = -2.0 * (x * z - w * y)
    half_pi = 0.5 * math.pi
    if sarg <= -0.99999:
        return [0.0, -half_pi, 2.0 * math.atan2(x, -y)]
    if sarg >= 0.99999:
        return [0.0, half_pi, 2.0 * math.atan2(-x, y)]
    return [math.atan2(2.0 * (y * z + w * x), squ - sqx - sqy + sqz), math.asin(sarg),
            math.atan2(2.0 * (x * y + w * z), squ + sqx - sqy - sqz)]


class Robot:
    def __init__(self, settings, mjcf):
        self.s = settings
        with open(mjcf) as f:
            self.m = mujoco.MjModel.from_xml_string(f.read())
        self.d = mujoco.MjData(self.m)
        m = self.m
        with open(settings["robot"]) as f:
            spec = yaml.load(f, Loader=Yaml12Loader)
        body = lambda name: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, name)
        joint = lambda name: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)
        actuator = lambda name: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, name)
        missing = [n for n in spec["motors"] if joint(n) < 0] + [n for n in spec["feet"] if body(n) < 0]
        if missing:
            sys.exit(f"error: MJCF {mjcf}: missing {', '.join(missing)}")
        self.qpos = [m.jnt_qposadr[joint(n)] for n in spec["motors"]]
        self.dof = [m.jnt_dofadr[joint(n)] for n in spec["motors"]]
        self.act = [actuator(f"{n}/motor") for n in spec["motors"]]
        self.feet = [body(n) for n in spec["feet"]]
        # The base: the free joint's body.
        free = [j for j in range(m.njnt) if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE]
        self.base = m.jnt_bodyid[free[0]]
        d = self.d
        for a, q in zip(self.qpos, settings["initial_pose"]):
            d.qpos[a] = q
        if settings["start_frame"] == "com":
            # The base's centre of mass at (0, 0, base_height), upright: the
            # free joint holds the body frame, the COM is body_ipos from it.
            iquat = m.body_iquat[self.base]
            frame = np.zeros(4)
            mujoco.mju_negQuat(frame, iquat)
            lever = np.zeros(3)
            mujoco.mju_rotVecQuat(lever, m.body_ipos[self.base], frame)
            com = [0.0, 0.0, settings["base_height"]]
            d.qpos[0:3] = [com[i] - lever[i] for i in range(3)]
            d.qpos[3:7] = frame
        motor = settings["motor"]
        self.kp, self.kd, self.limit = motor["kp"], motor["kd"], motor["torque_limit"]
        self.dt = m.opt.timestep
        self.steps = 0

    def substep(self, targets):
        d = self.d
        for i in range(12):
            if targets is None:
                tau = 0.0
            else:
                q, qd = d.qpos[self.qpos[i]], d.qvel[self.dof[i]]
                tau = min(max(self.kp[i] * (targets[i] - q) - self.kd[i] * qd, -self.limit),
                          self.limit)
            d.ctrl[self.act[i]] = tau
        mujoco.mj_step(self.m, d)
        self.steps += 1

    def control_step(self, targets):
        for _ in range(self.s["substeps"]):
            self.substep(targets)

    def row(self):
        m, d = self.m, self.d
        # mj_kinematics renormalizes the free joint's quaternion in qpos in
        # place; a readout must not change the state, so qpos is restored.
        qpos = d.qpos.copy()
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        mujoco.mj_comVel(m, d)
        d.qpos[:] = qpos
        b = self.base
        wxyz = np.zeros(4)
        mujoco.mju_mat2Quat(wxyz, d.ximat[b])
        xyzw = [wxyz[1], wxyz[2], wxyz[3], wxyz[0]]
        vel = np.zeros(6)
        mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_BODY, b, vel, 0)
        touching = set()
        for c in d.contact[:d.ncon]:
            bodies = [m.geom_bodyid[c.geom1], m.geom_bodyid[c.geom2]]
            touching.update(bodies)
        values = [self.steps * self.dt, *d.xipos[b], *rpy(xyzw), *vel[3:6], *vel[0:3]]
        values += [d.qpos[a] for a in self.qpos] + [d.qvel[a] for a in self.dof]
        values += [1.0 if f in touching else 0.0 for f in self.feet]
        for f in self.feet:
            values += list(d.xpos[f])
        return values


def defaults():
    """MuJoCo's defaults, read from a model that sets nothing: the `<option>`
    fields, a geom's contact parameters and a limited hinge's limit
    parameters, with gaitlab's names (`MujocoSettings`)."""
    m = mujoco.MjModel.from_xml_string(
        "<mujoco><worldbody><body><joint type='hinge' limited='true' range='0 1'/>"
        "<geom type='sphere' size='0.1'/></body></worldbody></mujoco>")
    o = m.opt
    names = {"integrator": ["euler", "rk4", "implicit"], "cone": ["pyramidal", "elliptic"],
             "solver": ["pgs", "cg", "newton"]}
    return {
        "time_step": o.timestep, "gravity": list(o.gravity),
        "integrator": names["integrator"][o.integrator], "cone": names["cone"][o.cone],
        "solver": names["solver"][o.solver], "iterations": o.iterations, "tolerance": o.tolerance,
        "noslip_iterations": o.noslip_iterations, "impratio": o.impratio,
        "contact_solref": list(m.geom_solref[0]), "contact_solimp": list(m.geom_solimp[0]),
        "condim": int(m.geom_condim[0]), "margin": float(m.geom_margin[0]),
        "limit_solref": list(m.jnt_solref[0]), "limit_solimp": list(m.jnt_solimp[0]),
        "armature": float(m.dof_armature[0]),
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--settings")
    ap.add_argument("--mjcf")
    ap.add_argument("--targets")
    ap.add_argument("--limp", type=int, help="zero torque for this many control steps")
    ap.add_argument("--out")
    ap.add_argument("--version", action="store_true")
    ap.add_argument("--defaults", action="store_true")
    a = ap.parse_args()
    if a.defaults:
        print(json.dumps(defaults()))
        return
    if a.version:
        print(json.dumps({"bindings": mujoco.__version__, "library": mujoco.mj_versionString()}))
        return
    if not (a.settings and a.mjcf and a.out and (a.targets or a.limp is not None)):
        ap.error("--settings, --mjcf, --out and one of --targets or --limp are needed")
    with open(a.settings) as f:
        settings = yaml.load(f, Loader=Yaml12Loader)
    if not settings.get("mujoco"):
        sys.exit(f"error: settings file {a.settings}: not a MuJoCo world (no `mujoco` settings)")
    robot = Robot(settings, a.mjcf)
    drive = read_targets(a.targets) if a.targets else [None] * a.limp
    rows = []
    for targets in drive:
        robot.control_step(targets)
        rows.append(robot.row())
    text = ",".join(header()) + "\n"
    text += "".join(",".join(f"{v:.17e}" for v in r) + "\n" for r in rows)
    write_atomic(a.out, text)


if __name__ == "__main__":
    main()
