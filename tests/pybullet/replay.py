#!/usr/bin/env python3
"""The pybullet side of gaitlab's cross-check.

Loads pybullet_data's plane.urdf or plane_implicit.urdf and a URDF in pybullet
(DIRECT mode), sets what the paper's code sets from a gaitlab settings file
(the same YAML `gaitlab sim --settings` reads, `SimSetup` in
src/robot/quadruped.rs)
and leaves everything else at pybullet's defaults (a file that departs from
one is refused), disables
pybullet's default motors, applies the PD torque in Python every substep as the
paper's code does, replays a targets CSV (or limp, zero torque) and writes the
CSV columns of `gaitlab sim`.

    python3 tests/pybullet/replay.py --settings S.yaml --targets T.csv --out O.csv
    python3 tests/pybullet/replay.py --settings S.yaml --limp 300 --out O.csv
    python3 tests/pybullet/replay.py --settings S.yaml --bench 2000   # speed

The motor joints and feet are the robot spec's (`robot`, a YAML file such as
assets/a1/robot.yaml: `motors`, `feet`).
"""
import argparse
import json
import os
import re
import struct
import sys
import time

import pybullet as pb
import pybullet_data
import yaml

# The sections and keys of a settings file (`SimSetup` in src/robot/quadruped.rs).
# gaitlab's defaults live on the Rust side only (this script knows pybullet's,
# below): it takes complete files, as `gaitlab crosscheck` writes them and
# experiments/sim/*.yaml spell out.
KEYS = {
    "robot": None, "urdf": None, "engine": None, "import": None, "ground": None, "motor": None,
    "foot_lateral_friction": None, "link_dynamics": None, "substeps": None,
    "base_height": None, "start_frame": None, "initial_pose": None, "blow_up_speed": None,
    "control_latency": None,
}


class Yaml12Loader(yaml.SafeLoader):
    """PyYAML follows YAML 1.1, where `1e-5` is a string; Rust's serde
    writes YAML 1.2, where it is a float. Resolve floats the 1.2 way."""


Yaml12Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?$|^[-+]?\.(inf|Inf|INF)$|^\.(nan|NaN|NAN)$"),
    list("-+0123456789."))


def f32(v):
    """A Bullet default written as a float literal (0.04f), as a double."""
    return struct.unpack("f", struct.pack("f", v))[0]


# pybullet's own values of what the paper's code never sets, from bullet3
# (PhysicsServerCommandProcessor::createEmptyDynamicsWorld, btContactSolverInfo,
# btMultiBody, URDF2Bullet). A settings file that departs from one of them
# cannot be reproduced by the paper's code, and is refused: the cross-check
# tests pybullet's defaults, it does not copy gaitlab's values into pybullet.
PYBULLET_DEFAULTS = {
    ("engine", "erp"): 0.2, ("engine", "contact_erp"): 0.08, ("engine", "friction_erp"): 0.2,
    ("engine", "global_cfm"): 0.0, ("engine", "split_impulse"): True,
    ("engine", "split_impulse_penetration_threshold"): f32(-0.04),
    ("engine", "linear_slop"): 1e-5, ("engine", "warmstarting_factor"): 0.1,
    ("engine", "restitution_velocity_threshold"): f32(0.2),
    ("engine", "least_squares_residual_threshold"): 1e-7,
    ("engine", "contact_breaking_threshold"): 0.02, ("engine", "broadphase_margin"): 0.0,
    ("import", "cylinder_hull_segments"): 32, ("import", "collision_margin"): 0.001,
    ("import", "max_applied_impulse"): 1000.0, ("import", "max_coordinate_velocity"): 100.0,
    ("import", "disabled_motor_rows"): True, ("import", "broadphase_self_pairs"): True,
    ("ground", "size"): [200.0, 200.0, 10.0],
}
# What the paper's code (MetaGym's LocomotionGymEnv and motion_imitation's
# robot) does set, and so this script sets from the file: time step, solver
# iterations, gravity, cone friction, the ground (plane.urdf or
# plane_implicit.urdf) and its friction, the robot's damping (changeDynamics
# on the base), foot friction, masses and inertias, the loadURDF flags.
DAMPING_DEFAULT = f32(0.04)


def load_settings(path):
    with open(path) as f:
        settings = yaml.load(f, Loader=Yaml12Loader) or {}
    for key in settings:
        if key not in KEYS:
            sys.exit(f"error: settings file {path}: unknown key '{key}'")
    for key in KEYS:
        if key not in settings:
            sys.exit(f"error: settings file {path}: missing key '{key}' (this script takes "
                     "complete files, as `gaitlab crosscheck` writes them)")
    for (section, key), value in PYBULLET_DEFAULTS.items():
        if settings[section].get(key) != value:
            sys.exit(f"error: settings file {path}: {section}.{key} is {settings[section].get(key)}, "
                     f"pybullet's default is {value}, and the paper's code does not set it")
    return settings


class Robot:
    """The world of the paper's code: plane first, then the robot."""

    def __init__(self, settings):
        self.s = settings
        e, imp = settings["engine"], settings["import"]
        self.client = pb.connect(pb.DIRECT)
        c = self.client
        pb.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=c)
        pb.setTimeStep(e["time_step"], physicsClientId=c)
        pb.setPhysicsEngineParameter(numSolverIterations=e["solver_iterations"],
                                     enableConeFriction=int(e["cone_friction"]), physicsClientId=c)
        pb.setGravity(*e["gravity"], physicsClientId=c)
        ground = {"box": "plane.urdf", "plane": "plane_implicit.urdf"}[settings["ground"]["shape"]]
        self.ground = pb.loadURDF(ground, physicsClientId=c)
        pb.changeDynamics(self.ground, -1, lateralFriction=settings["ground"]["lateral_friction"],
                          physicsClientId=c)
        flags = 0
        if imp["self_collision"]:
            flags |= pb.URDF_USE_SELF_COLLISION
        if imp["inertia_from_file"]:
            flags |= pb.URDF_USE_INERTIA_FROM_FILE
        if imp["implicit_cylinder"]:
            flags |= pb.URDF_USE_IMPLICIT_CYLINDER
        urdf = settings["urdf"]
        if not os.path.exists(urdf):
            sys.exit(f"error: URDF file {urdf}: not found")
        self.id = pb.loadURDF(urdf, [0, 0, settings["base_height"]], [0, 0, 0, 1],
                              flags=flags, physicsClientId=c)
        if settings["start_frame"] == "com":
            pb.resetBasePositionAndOrientation(self.id, [0, 0, settings["base_height"]],
                                               [0, 0, 0, 1], physicsClientId=c)
        joints = {}
        links = {}
        for j in range(pb.getNumJoints(self.id, physicsClientId=c)):
            info = pb.getJointInfo(self.id, j, physicsClientId=c)
            joints[info[1].decode()] = j
            links[info[12].decode()] = j
        spec_path = settings["robot"]
        if not os.path.exists(spec_path):
            sys.exit(f"error: robot spec {spec_path}: not found")
        with open(spec_path) as f:
            spec = yaml.load(f, Loader=Yaml12Loader)
        motors, feet = spec["motors"], spec["feet"]
        missing = [m for m in motors if m not in joints] + [f for f in feet if f not in links]
        if missing:
            sys.exit(f"error: URDF file {urdf}: missing {', '.join(missing)}")
        self.motors = [joints[m] for m in motors]
        self.feet = [links[f] for f in feet]
        if (imp["linear_damping"], imp["angular_damping"]) != (DAMPING_DEFAULT, DAMPING_DEFAULT):
            # Damping is one value per multibody (link -1 sets it).
            pb.changeDynamics(self.id, -1, linearDamping=imp["linear_damping"],
                              angularDamping=imp["angular_damping"], physicsClientId=c)
        for d in settings["link_dynamics"]:
            link = -1 if d["link"] == pb.getBodyInfo(self.id, physicsClientId=c)[0].decode() \
                else links.get(d["link"])
            if link is None:
                sys.exit(f"error: settings file: link_dynamics names no link '{d['link']}'")
            info = pb.getDynamicsInfo(self.id, link, physicsClientId=c)
            pb.changeDynamics(self.id, link, mass=info[0] * d["mass_scale"], physicsClientId=c)
            pb.changeDynamics(self.id, link, localInertiaDiagonal=[
                i * k for i, k in zip(info[2], d["inertia_scale"])], physicsClientId=c)
        if settings["foot_lateral_friction"] is not None:
            for f in self.feet:
                pb.changeDynamics(self.id, f, lateralFriction=settings["foot_lateral_friction"],
                                  physicsClientId=c)
        # Disable pybullet's default velocity motors, as the paper's code does.
        pb.setJointMotorControlArray(self.id, self.motors, pb.VELOCITY_CONTROL,
                                     forces=[0.0] * 12, physicsClientId=c)
        for j, q in zip(self.motors, settings["initial_pose"]):
            pb.resetJointState(self.id, j, q, 0.0, physicsClientId=c)
        m = settings["motor"]
        self.kp, self.kd, self.limit = m["kp"], m["kd"], m["torque_limit"]
        self.dt = e["time_step"]
        self.steps = 0

    def substep(self, targets):
        c = self.client
        if targets is None:
            tau = [0.0] * 12
        else:
            states = pb.getJointStates(self.id, self.motors, physicsClientId=c)
            tau = []
            for i, (q, qd, _, _) in enumerate(states):
                t = self.kp[i] * (targets[i] - q) - self.kd[i] * qd
                tau.append(min(max(t, -self.limit), self.limit))
        pb.setJointMotorControlArray(self.id, self.motors, pb.TORQUE_CONTROL, forces=tau,
                                     physicsClientId=c)
        pb.stepSimulation(physicsClientId=c)
        self.steps += 1

    def paper_pd(self, targets):
        """What the paper's code does before each substep: read the robot
        state (motion_imitation's ReceiveObservation: base pose, base
        velocity, joint states), compute the PD torque in Python and send it.
        Returns the torques and joint states."""
        c = self.client
        pb.getBasePositionAndOrientation(self.id, physicsClientId=c)
        pb.getBaseVelocity(self.id, physicsClientId=c)
        states = pb.getJointStates(self.id, self.motors, physicsClientId=c)
        tau = [min(max(self.kp[i] * (targets[i] - s[0]) - self.kd[i] * s[1], -self.limit), self.limit)
               for i, s in enumerate(states)]
        pb.setJointMotorControlArray(self.id, self.motors, pb.TORQUE_CONTROL, forces=tau,
                                     physicsClientId=c)
        return tau, states

    def control_step(self, targets):
        for _ in range(self.s["substeps"]):
            self.substep(targets)

    def row(self):
        c = self.client
        pos, orn = pb.getBasePositionAndOrientation(self.id, physicsClientId=c)
        rpy = pb.getEulerFromQuaternion(orn)
        lin, ang = pb.getBaseVelocity(self.id, physicsClientId=c)
        states = pb.getJointStates(self.id, self.motors, physicsClientId=c)
        contacts = set(cp[3] for cp in pb.getContactPoints(bodyA=self.id, bodyB=self.ground,
                                                            physicsClientId=c))
        feet = pb.getLinkStates(self.id, self.feet, computeLinkVelocity=1,
                               computeForwardKinematics=1, physicsClientId=c)
        values = [self.steps * self.dt, *pos, *rpy, *lin, *ang]
        values += [s[0] for s in states] + [s[1] for s in states]
        values += [1.0 if f in contacts else 0.0 for f in self.feet]
        for f in feet:
            values += list(f[0])
        return values


def header():
    h = ["t", "x", "y", "z", "roll", "pitch", "yaw", "vx", "vy", "vz", "wx", "wy", "wz"]
    h += [f"q{i}" for i in range(12)] + [f"qd{i}" for i in range(12)]
    h += ["c_FR", "c_FL", "c_RR", "c_RL"]
    h += [f"foot_{leg}_{a}" for leg in ("FR", "FL", "RR", "RL") for a in "xyz"]
    return h


def read_targets(path):
    rows = []
    with open(path) as f:
        for i, line in enumerate(f):
            line = line.strip()
            if not line:
                continue
            try:
                rows.append([float(x) for x in line.split(",")])
            except ValueError:
                if i == 0:
                    continue
                sys.exit(f"error: targets file {path}: line {i + 1} is not numbers")
    return rows


def write_atomic(path, text):
    tmp = f"{path}.tmp{os.getpid()}"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def bench(settings, steps, repeats):
    """Standing A1 under the PD, the way the paper's code runs it
    (motion_imitation's A1 via ETG-RL): every 2 ms substep reads the robot
    state (ReceiveObservation: base pose, base velocity, joint states),
    computes the PD torque in Python, sends it and steps; every control step
    reads what the RL observation needs (contacts, foot states). Reports the
    control steps/s of that loop and of the time inside stepSimulation alone
    (pybullet's engine), best of `repeats` runs."""
    targets = [0.0, 0.9, -1.8] * 4
    best_loop, best_engine = 0.0, 0.0
    for _ in range(repeats):
        robot = Robot(settings)
        c = robot.client
        inside = 0.0
        start = time.perf_counter()
        for _ in range(steps):
            for _ in range(settings["substeps"]):
                robot.paper_pd(targets)
                t0 = time.perf_counter()
                pb.stepSimulation(physicsClientId=c)
                inside += time.perf_counter() - t0
            robot.row()
        total = time.perf_counter() - start
        best_loop = max(best_loop, steps / total)
        best_engine = max(best_engine, steps / inside)
        pb.disconnect(physicsClientId=c)
    print(json.dumps({"steps": steps, "repeats": repeats, "loop_control_steps_per_s": best_loop,
                      "engine_control_steps_per_s": best_engine}))


def paper_observation_reward(robot, n_links, energy):
    """The paper's 49-D observation (yaw-frame velocity, contacts, rpy, body
    rates, joints, a zero FTG slice) and eq. 5-8 reward (toe velocities,
    non-foot contacts, energy) of one control step, and whether the robot
    fell (|roll| or |pitch| > 0.8 rad, base below 0.15 m). Shared with
    tests/sb3/train.py."""
    import math
    c = robot.client
    pos, orn = pb.getBasePositionAndOrientation(robot.id, physicsClientId=c)
    lin, ang = pb.getBaseVelocity(robot.id, physicsClientId=c)
    roll, pitch, yaw = pb.getEulerFromQuaternion(orn)
    m = pb.getMatrixFromQuaternion(orn)
    rates = [m[0] * ang[0] + m[3] * ang[1] + m[6] * ang[2],
             m[1] * ang[0] + m[4] * ang[1] + m[7] * ang[2],
             m[2] * ang[0] + m[5] * ang[1] + m[8] * ang[2]]
    cy, sy = math.cos(yaw), math.sin(yaw)
    vel = [cy * lin[0] + sy * lin[1], -sy * lin[0] + cy * lin[1], lin[2]]
    states = pb.getJointStates(robot.id, robot.motors, physicsClientId=c)
    touching = set(cp[3] for cp in pb.getContactPoints(bodyA=robot.id, bodyB=robot.ground,
                                                        physicsClientId=c))
    contacts = [1.0 if f in touching else 0.0 for f in robot.feet]
    feet = pb.getLinkStates(robot.id, robot.feet, computeLinkVelocity=1,
                            computeForwardKinematics=1, physicsClientId=c)
    obs = vel + contacts + [roll, pitch, yaw] + rates
    obs += [s[0] for s in states] + [s[1] for s in states] + [0.0] * 12
    collisions = sum(1 for k in touching if k not in robot.feet and k < n_links)
    r = (1.0 * lin[0] + 0.2 * sum(f[6][0] for f in feet)
         - 0.3 * math.sqrt(roll * roll + pitch * pitch) - 0.1 * collisions
         - 0.1 * max(4 - sum(contacts) - 2, 0) - 0.1 * energy)
    fell = abs(roll) > 0.8 or abs(pitch) > 0.8 or pos[2] < 0.15
    return obs, r, fell


def bench_env(settings, steps, repeats):
    """The gait environment's work in pybullet, one env on one core: the
    paper-style loop of `bench`, plus every control step the 49-D
    observation (yaw-frame velocity, contacts, rpy, body rates, joints, a
    zero FTG slice) and the eq. 5-8 reward (toe velocities, non-foot
    contacts, energy). Best control steps/s of `repeats` runs."""
    import math
    targets = [0.0, 0.9, -1.8] * 4
    dt = settings["engine"]["time_step"]
    best = 0.0
    for _ in range(repeats):
        robot = Robot(settings)
        c = robot.client
        n_links = pb.getNumJoints(robot.id, physicsClientId=c)
        start = time.perf_counter()
        for _ in range(steps):
            energy = 0.0
            for _ in range(settings["substeps"]):
                tau, states = robot.paper_pd(targets)
                energy += abs(sum(t * s[1] for t, s in zip(tau, states))) * dt
                pb.stepSimulation(physicsClientId=c)
            obs, r, _ = paper_observation_reward(robot, n_links, energy)
            assert len(obs) == 49 and math.isfinite(r)
        best = max(best, steps / (time.perf_counter() - start))
        pb.disconnect(physicsClientId=c)
    print(json.dumps({"steps": steps, "repeats": repeats, "env_control_steps_per_s": best}))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--settings", required=True)
    ap.add_argument("--urdf", help="override the settings' URDF")
    ap.add_argument("--targets")
    ap.add_argument("--limp", type=int, help="zero torque for this many control steps")
    ap.add_argument("--out")
    ap.add_argument("--bench", type=int, help="benchmark this many standing control steps")
    ap.add_argument("--bench-env", type=int, help="benchmark the gait env's work for this many steps")
    ap.add_argument("--repeats", type=int, default=3, help="benchmark runs (best is reported)")
    args = ap.parse_args()
    settings = load_settings(args.settings)
    if args.urdf:
        settings["urdf"] = args.urdf
    if args.bench:
        bench(settings, args.bench, args.repeats)
        return
    if args.bench_env:
        bench_env(settings, args.bench_env, args.repeats)
        return
    if (args.targets is None) == (args.limp is None):
        sys.exit("error: give exactly one of --targets and --limp")
    robot = Robot(settings)
    rows = read_targets(args.targets) if args.targets else [None] * args.limp
    lines = [",".join(header())]
    for targets in rows:
        robot.control_step(targets)
        lines.append(",".join(f"{v:.17e}" for v in robot.row()))
    write_atomic(args.out, "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
