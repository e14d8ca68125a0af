#!/usr/bin/env python3
"""The pybullet side of gaitlab's cross-check.

Loads a URDF and pybullet's plane.urdf in pybullet (DIRECT mode), applies the
engine, import and motor settings of a gaitlab settings file (the same YAML
`gaitlab sim --settings` reads, `A1Setup` in src/robot/a1.rs), disables
pybullet's default motors, applies the PD torque in Python every substep as the
paper's code does, replays a targets CSV (or limp, zero torque) and writes the
CSV columns of `gaitlab sim`.

    python3 tests/pybullet/replay.py --settings S.yaml --targets T.csv --out O.csv
    python3 tests/pybullet/replay.py --settings S.yaml --limp 300 --out O.csv
    python3 tests/pybullet/replay.py --settings S.yaml --bench 2000   # speed

Only the A1's motor and foot names are assumed (FR/FL/RR/RL _hip_joint,
_upper_joint, _lower_joint, _toe).
"""
import argparse
import json
import os
import sys
import time

import pybullet as pb
import pybullet_data
import yaml

MOTORS = [f"{leg}_{j}_joint" for leg in ("FR", "FL", "RR", "RL") for j in ("hip", "upper", "lower")]
FEET = ["FR_toe", "FL_toe", "RR_toe", "RL_toe"]

# gaitlab's defaults (src/sim/engine.rs, src/robot/a1.rs); the settings file
# overrides them key by key, as serde does on the Rust side.
DEFAULTS = {
    "urdf": "assets/a1/a1.urdf",
    "engine": {
        "time_step": 0.002, "gravity": [0.0, 0.0, -9.81], "solver_iterations": 23,
        "erp": 0.2, "contact_erp": 0.08, "friction_erp": 0.2, "global_cfm": 0.0,
        "split_impulse": True, "split_impulse_penetration_threshold": -0.04,
        "linear_slop": 1e-5, "warmstarting_factor": 0.1,
        "restitution_velocity_threshold": 0.2, "least_squares_residual_threshold": 1e-7,
        "contact_breaking_threshold": 0.02, "broadphase_margin": 0.0,
    },
    "import": {
        "self_collision": False, "inertia_from_file": False, "implicit_cylinder": False,
        "cylinder_hull_segments": 32, "collision_margin": 0.001, "linear_damping": 0.04,
        "angular_damping": 0.04, "max_applied_impulse": 1000.0, "max_coordinate_velocity": 100.0,
        "disabled_motor_rows": True,
    },
    "ground": {"lateral_friction": 5.0, "size": [200.0, 200.0, 10.0]},
    "motor": {"kp": [80.0] * 12, "kd": [1.0, 2.0, 2.0] * 4, "torque_limit": 33.5},
    "foot_lateral_friction": 1.0,
    "substeps": 13,
    "base_height": 0.28,
    "initial_pose": [0.0, 0.9, -1.8] * 4,
    "blow_up_speed": 100.0,
}


def load_settings(path):
    settings = json.loads(json.dumps(DEFAULTS))
    if path:
        with open(path) as f:
            given = yaml.safe_load(f) or {}
        for key, value in given.items():
            if key not in settings:
                sys.exit(f"error: settings file {path}: unknown key '{key}'")
            if isinstance(settings[key], dict):
                for k, v in value.items():
                    if k not in settings[key]:
                        sys.exit(f"error: settings file {path}: unknown key '{key}.{k}'")
                    settings[key][k] = v
            else:
                settings[key] = value
    # Settings pybullet fixes and does not expose: they must be its values.
    fixed = {("engine", "broadphase_margin"): 0.0, ("import", "cylinder_hull_segments"): 32,
             ("import", "collision_margin"): 0.001, ("import", "max_applied_impulse"): 1000.0,
             ("ground", "size"): [200.0, 200.0, 10.0], ("import", "disabled_motor_rows"): True}
    for (section, key), value in fixed.items():
        if settings[section][key] != value:
            sys.exit(f"error: pybullet cannot set {section}.{key} (fixed at {value})")
    return settings


class Robot:
    """The world of the paper's code: plane first, then the robot."""

    def __init__(self, settings):
        self.s = settings
        e, imp = settings["engine"], settings["import"]
        self.client = pb.connect(pb.DIRECT)
        c = self.client
        pb.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=c)
        pb.setPhysicsEngineParameter(
            fixedTimeStep=e["time_step"], numSolverIterations=e["solver_iterations"],
            erp=e["erp"], contactERP=e["contact_erp"], frictionERP=e["friction_erp"],
            globalCFM=e["global_cfm"], useSplitImpulse=int(e["split_impulse"]),
            splitImpulsePenetrationThreshold=e["split_impulse_penetration_threshold"],
            contactSlop=e["linear_slop"], warmStartingFactor=e["warmstarting_factor"],
            restitutionVelocityThreshold=e["restitution_velocity_threshold"],
            solverResidualThreshold=e["least_squares_residual_threshold"],
            contactBreakingThreshold=e["contact_breaking_threshold"], numSubSteps=0,
            physicsClientId=c)
        pb.setGravity(*e["gravity"], physicsClientId=c)
        self.ground = pb.loadURDF("plane.urdf", physicsClientId=c)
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
        joints = {}
        links = {}
        for j in range(pb.getNumJoints(self.id, physicsClientId=c)):
            info = pb.getJointInfo(self.id, j, physicsClientId=c)
            joints[info[1].decode()] = j
            links[info[12].decode()] = j
        missing = [m for m in MOTORS if m not in joints] + [f for f in FEET if f not in links]
        if missing:
            sys.exit(f"error: URDF file {urdf}: missing {', '.join(missing)}")
        self.motors = [joints[m] for m in MOTORS]
        self.feet = [links[f] for f in FEET]
        for link in range(-1, pb.getNumJoints(self.id, physicsClientId=c)):
            pb.changeDynamics(self.id, link, linearDamping=imp["linear_damping"],
                              angularDamping=imp["angular_damping"],
                              maxJointVelocity=imp["max_coordinate_velocity"], physicsClientId=c)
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
            values += list(f[4])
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


def bench(settings, steps):
    """Control steps/s of the paper-style loop (Python PD every substep plus
    the observation reads an RL env does each control step), and the time
    spent inside stepSimulation alone."""
    robot = Robot(settings)
    targets = [0.0, 0.9, -1.8] * 4
    inside = 0.0
    start = time.perf_counter()
    for k in range(steps):
        for _ in range(settings["substeps"]):
            states = pb.getJointStates(robot.id, robot.motors, physicsClientId=robot.client)
            tau = [min(max(robot.kp[i] * (targets[i] - s[0]) - robot.kd[i] * s[1], -robot.limit),
                       robot.limit) for i, s in enumerate(states)]
            pb.setJointMotorControlArray(robot.id, robot.motors, pb.TORQUE_CONTROL, forces=tau,
                                         physicsClientId=robot.client)
            t0 = time.perf_counter()
            pb.stepSimulation(physicsClientId=robot.client)
            inside += time.perf_counter() - t0
        robot.row()
    total = time.perf_counter() - start
    print(json.dumps({"steps": steps, "loop_control_steps_per_s": steps / total,
                      "engine_control_steps_per_s": steps / inside}))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--settings")
    ap.add_argument("--urdf", help="override the settings' URDF")
    ap.add_argument("--targets")
    ap.add_argument("--limp", type=int, help="zero torque for this many control steps")
    ap.add_argument("--out")
    ap.add_argument("--bench", type=int, help="benchmark this many standing control steps")
    args = ap.parse_args()
    settings = load_settings(args.settings)
    if args.urdf:
        settings["urdf"] = args.urdf
    if args.bench:
        bench(settings, args.bench)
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
