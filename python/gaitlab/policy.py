#!/usr/bin/env python3
"""A gaitlab policy without gaitlab: numpy only, no gaitlab import.

Reads the archive `gaitlab export RUN_DIR/ALG/seedK` writes (policy.npz)
and computes, as gaitlab does, the policy's action for an observation and
the joint position targets (the PD set points, rad) at a time since reset:

    policy = Policy("policy.npz")
    action = policy.action(obs)        # 12 values; gaitlab clips them to [-1, 1]
    targets = policy.targets(obs, t)   # pose + generator + bound * clip(action)

The observation is the 49-D vector gaitlab's environment gives (its order:
src/env/observation.rs). The arithmetic, step by step:
- normaliser: z = clip((x - mean) / sqrt(var + 1e-8), -clip, clip), from
  the observation rounded to float32; without one, z = x;
- network: float32 layers h = W h + b, the activation between them;
- action: the first 12 outputs, through tanh for SAC (`squash`);
- generator (eq. 9-12): a CPG o = A sin(phi + w t), A sin(phi + B + w t)
  drives Gaussian kernels at the given centres; W v + b is the (x, z) foot
  offset; FR and RL run at t, FL and RR half a period later; each foot
  target goes through the leg's analytic inverse kinematics, and the joint
  offsets are the angles minus the standing pose.

`python3 policy.py policy.npz` checks this file against the archive's own
record of gaitlab's actions and targets and prints the largest deviations.
"""
import json
import math
import sys

import numpy as np

ACTIVATIONS = {
    "tanh": np.tanh,
    "relu": lambda h: np.maximum(h, np.float32(0)),
    "elu": lambda h: np.where(h > 0, h, np.expm1(h)),
}


class Policy:
    def __init__(self, path):
        z = np.load(path)
        self.meta = m = json.loads(bytes(z["meta.json"]).decode())
        if m.get("format") != "gaitlab-policy" or m.get("version") != 1:
            raise ValueError(f"{path}: not a version-1 gaitlab policy archive")
        self.layers = [(z[f"actor.{i}.weight"], z[f"actor.{i}.bias"]) for i in range(m["layers"])]
        self.mean = z["obs.mean"] if m["normalize"] else None
        self.var = z["obs.var"] if m["normalize"] else None
        self.pose = z["pose"]
        self.ftg = {k[4:]: z[k] for k in z.files if k.startswith("ftg.")} if m["ftg"] else None
        self.legs = {k[5:]: z[k] for k in z.files if k.startswith("legs.")}
        self.check = {k[6:]: z[k] for k in z.files if k.startswith("check.")}

    def action(self, obs):
        m = self.meta
        x = np.asarray(obs, dtype=np.float64).astype(np.float32)
        if self.mean is not None:
            z = (x.astype(np.float64) - self.mean) / np.sqrt(self.var + m["var_eps"])
            x = np.clip(z, -m["obs_clip"], m["obs_clip"]).astype(np.float32)
        for i, (w, b) in enumerate(self.layers):
            x = w @ x + b
            if i + 1 < len(self.layers):
                x = ACTIVATIONS[m["activation"]](x)
        a = x[: m["action_dim"]]
        return (np.tanh(a) if m["squash"] else a).astype(np.float64)

    def _ik(self, leg, foot):
        """Foot position (URDF base frame) to [abduction, hip, knee]."""
        hip = self.legs["hip"][leg]
        l1, l2 = self.legs["thigh_length"][leg], self.legs["calf_length"][leg]
        d, margin = self.legs["thigh_offset"][leg], 1e-9
        x, y, z = foot[0] - hip[0], foot[1] - hip[1], foot[2] - hip[2]
        zp2 = y * y + z * z - d * d
        if math.isnan(zp2) or zp2 <= margin * margin:
            zp2 = margin * margin
        zp = -math.sqrt(zp2)
        q0 = math.atan2(z, y) - math.atan2(zp, d)
        dist = math.sqrt(x * x + zp * zp)
        lo, hi = abs(l1 - l2) + margin, l1 + l2 - margin
        if dist > hi or dist < lo:
            target = min(max(dist, lo), hi)
            if dist > 0:
                x, zp = x * (target / dist), zp * (target / dist)
            else:
                zp = -target
            dist = target
        cos_knee = min(max((dist * dist - l1 * l1 - l2 * l2) / (2 * l1 * l2), -1.0), 1.0)
        q2 = -math.acos(cos_knee)
        q1 = math.atan2(-x, -zp) - math.atan2(l2 * math.sin(q2), l1 + l2 * math.cos(q2))
        return [(q0 + math.pi) % (2 * math.pi) - math.pi, q1, q2]

    def ftg_offsets(self, t):
        """The generator's 12 joint offsets at time t (s) since reset."""
        out = np.zeros(12)
        if self.ftg is None:
            return out
        f = self.ftg
        amplitude, shift, phase, period = f["cpg"]
        w = 2 * math.pi / period
        for leg, s in enumerate([t, t + 0.5 * period, t + 0.5 * period, t]):
            o = (amplitude * math.sin(phase + w * s), amplitude * math.sin(phase + shift + w * s))
            c = f["centres"]
            v = np.exp(-((o[0] - c[:, 0]) ** 2 + (o[1] - c[:, 1]) ** 2) / f["sigma_sq"])
            dx, dz = (sum(wk * vk for wk, vk in zip(f["weights"][r], v)) + f["bias"][r] for r in (0, 1))
            n, com = f["nominal_feet"][leg], f["com_offset"]
            q = self._ik(leg, [n[0] + com[0] + dx, n[1] + com[1], n[2] + com[2] + dz])
            out[3 * leg : 3 * leg + 3] = np.array(q) - self.pose[3 * leg : 3 * leg + 3]
        return out

    def targets(self, obs, t):
        residual = np.clip(self.action(obs), -1.0, 1.0) * self.meta["residual_bound"]
        ftg = self.ftg_offsets(t)
        if self.meta["addition"] == "pose+(residual+ftg)":
            return self.pose + (residual + ftg)
        return self.pose + ftg + residual


def main(path):
    p = Policy(path)
    c = p.check
    da = max(np.abs(p.action(o) - a).max() for o, a in zip(c["obs"], c["action"]))
    dq = max(np.abs(p.targets(o, t) - q).max() for o, t, q in zip(c["obs"], c["t"], c["targets"]))
    # gaitlab's own generator offsets, from its targets less its residual.
    bound = p.meta["residual_bound"]
    dg = max(np.abs(p.ftg_offsets(t) - (q - p.pose - np.clip(a, -1, 1) * bound)).max()
             for t, q, a in zip(c["t"], c["targets"], c["action"]))
    print(json.dumps({"steps": len(c["t"]), "max_action_deviation": float(da),
                      "max_target_deviation_rad": float(dq),
                      "max_generator_deviation_rad": float(dg)}))


if __name__ == "__main__":
    main(sys.argv[1])
