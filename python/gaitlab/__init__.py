"""gaitlab from Python: the paper's MDP as a gymnasium environment, and
gaitlab's trained policies outside gaitlab.

    import gaitlab
    env = gaitlab.make()                               # the README's world, the FTG on
    policy = gaitlab.load_policy("docs/results/sweep_long/eeppo/seed1")

The environment is gaitlab's own (Rust, the same code the trainer steps):
an experiment file's `env:` and `ftg:` sections, or keyword settings on top
of gaitlab's defaults.
"""
import os
import subprocess
import tempfile

import gymnasium
import numpy as np

from . import _gaitlab
from .policy import Policy

OBS_DIM = _gaitlab.OBS_DIM
ACTION_DIM = _gaitlab.ACTION_DIM
TERMS = tuple(_gaitlab.TERMS)

__all__ = ["make", "make_vec", "GaitEnv", "GaitVecEnv", "load_policy", "Policy"]


def _experiment_text(experiment, env):
    """An experiment file's text: `experiment` (a path) as it is, or a
    minimal one whose `env:` holds the keyword settings."""
    if experiment is not None:
        with open(experiment, encoding="utf-8") as f:
            return f.read(), str(experiment)
    import json

    lines = ["name: python", "algorithms: [ppo_fixed_ftg]", "seeds: [0]", "total_steps: 1",
             "eval_every: 1", "checkpoint_every: 256"]
    if env:
        # JSON is YAML: the settings as one flow mapping.
        lines.append("env: " + json.dumps(env))
    return "\n".join(lines) + "\n", "<gaitlab.make keyword settings>"


def _settings(profile, layer, reward, robot, episode_steps, env):
    env = dict(env or {})
    if profile is not None or robot is not None:
        sim = {"profile": profile or "metagym"}
        if robot is not None:
            sim["robot"] = robot
        env["sim"] = sim
    if layer is not None:
        env["layer"] = layer
    if reward is not None:
        env["reward"] = {"kind": reward} if isinstance(reward, str) else reward
    if episode_steps is not None:
        env["episode_steps"] = episode_steps
    return env


class GaitEnv(gymnasium.Env):
    """The paper's MDP: a 49-D observation, 12 residual actions in [-1, 1]
    (gaitlab clips them, times `env.residual_bound`, on top of the standing
    pose and the generator), the reward and the terminations of the
    experiment's `env:`; `info` holds the end reason and the reward terms."""

    metadata = {"render_modes": []}

    def __init__(self, text=None, origin=None, generator=True, *, job=None):
        self._env = _gaitlab.Env.from_job(str(job)) if job is not None else _gaitlab.Env(text, origin, generator)
        self.observation_space = gymnasium.spaces.Box(-np.inf, np.inf, (OBS_DIM,), np.float64)
        self.action_space = gymnasium.spaces.Box(-1.0, 1.0, (ACTION_DIM,), np.float64)
        self.episode_steps = self._env.episode_steps
        self.control_dt = self._env.control_dt

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return np.array(self._env.reset(seed), dtype=np.float64), {}

    def step(self, action):
        obs, reward, terminated, truncated, end, terms = self._env.step(
            np.asarray(action, dtype=np.float64).reshape(ACTION_DIM).tolist())
        info = {"end": end, "terms": dict(terms)}
        return np.array(obs, dtype=np.float64), reward, terminated, truncated, info

    def base_position(self):
        """The base's position in the world now (x forward, z up), m."""
        return np.array(self._env.base_position(), dtype=np.float64)


class GaitVecEnv(gymnasium.vector.VectorEnv):
    """N environments stepped on Rust threads. An environment whose episode
    ends is reset in the same step (gymnasium's SAME_STEP autoreset): its
    last observation is in `info["final_obs"]`, as are its end reason and
    its terms (`info["end"]`, `info["terms"]`)."""

    metadata = {"autoreset_mode": gymnasium.vector.AutoresetMode.SAME_STEP}

    def __init__(self, text, origin, num_envs, generator=True, threads=None):
        self._env = _gaitlab.VecEnv(text, origin, generator, num_envs, threads)
        self.num_envs = num_envs
        self.single_observation_space = gymnasium.spaces.Box(-np.inf, np.inf, (OBS_DIM,), np.float64)
        self.single_action_space = gymnasium.spaces.Box(-1.0, 1.0, (ACTION_DIM,), np.float64)
        self.observation_space = gymnasium.vector.utils.batch_space(self.single_observation_space, num_envs)
        self.action_space = gymnasium.vector.utils.batch_space(self.single_action_space, num_envs)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return np.array(self._env.reset(seed), dtype=np.float64), {}

    def step(self, actions):
        out = self._env.step(np.asarray(actions, dtype=np.float64).reshape(self.num_envs, ACTION_DIM).tolist())
        obs = np.array([o[0][0] for o in out], dtype=np.float64)
        reward = np.array([o[0][1] for o in out])
        terminated = np.array([o[0][2] for o in out])
        truncated = np.array([o[0][3] for o in out])
        # One entry per environment (None where the episode goes on), so
        # that equal-length observations are not stacked into a 2-D array.
        final_obs = np.empty(self.num_envs, dtype=object)
        end = np.empty(self.num_envs, dtype=object)
        for i, o in enumerate(out):
            final_obs[i] = None if o[1] is None else np.array(o[1], dtype=np.float64)
            end[i] = o[0][4]
        info = {"end": end, "terms": [dict(o[0][5]) for o in out], "final_obs": final_obs}
        return obs, reward, terminated, truncated, info


def make(experiment=None, *, job=None, generator=True, profile=None, layer=None, reward=None,
         robot=None, episode_steps=None, env=None):
    """A gymnasium environment of gaitlab's MDP: from an experiment file's
    `env:` and `ftg:` (`experiment`, a path), or from gaitlab's defaults with
    keyword settings: `profile` (a world under experiments/sim/, default
    metagym), `layer` (gaitlab or etgrl), `reward` (a kind, or a mapping of
    `env.reward`), `robot` (a robot spec path), `episode_steps`, `env` (any
    further `env:` keys). `generator`: the experiment's FTG, fitted as a
    fixed-FTG arm's, adds its joint offsets; False: the policy alone.
    `job` (RUN_DIR/ALG/seedK): the world a finished job trained in, with its
    own generator (an ES arm's last), checked as `gaitlab evaluate` checks it."""
    settings = _settings(profile, layer, reward, robot, episode_steps, env)
    if job is not None:
        if experiment is not None or settings:
            raise ValueError("give a job, or an experiment file or settings, not both")
        return GaitEnv(job=job)
    if experiment is not None and settings:
        raise ValueError("give an experiment file or keyword settings, not both")
    text, origin = _experiment_text(experiment, settings)
    return GaitEnv(text, origin, generator)


def make_vec(num_envs, experiment=None, *, generator=True, threads=None, **settings):
    """`num_envs` environments of `make`'s kind, stepped on Rust threads."""
    s = _settings(settings.pop("profile", None), settings.pop("layer", None),
                  settings.pop("reward", None), settings.pop("robot", None),
                  settings.pop("episode_steps", None), settings.pop("env", None))
    if settings:
        raise TypeError(f"unknown settings: {sorted(settings)}")
    if experiment is not None and s:
        raise ValueError("give an experiment file or keyword settings, not both")
    text, origin = _experiment_text(experiment, s)
    return GaitVecEnv(text, origin, num_envs, generator, threads)


def load_policy(job_dir, gaitlab_binary="gaitlab"):
    """The final policy of a gaitlab job (RUN_DIR/ALG/seedK) as a `Policy`
    (`policy.targets(obs, t)`, `policy.action(obs)`): exported with
    `gaitlab export` into a temporary archive and read by policy.py."""
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "policy.npz")
        subprocess.run([gaitlab_binary, "export", str(job_dir), "--out", out], check=True,
                       stdout=subprocess.DEVNULL)
        return Policy(out)
