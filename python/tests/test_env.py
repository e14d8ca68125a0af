"""The Python package's claims, run by tests/python.rs against the package
built from this tree: `python3 test_env.py EXPORT.npz JOB` (JOB's export).

- gymnasium's env checker passes, with and without the generator; a reset
  stands the robot at the origin (`base_position`);
- the Python env is gaitlab's env bit for bit: from the same start, the
  actions gaitlab's policy took (recorded by `gaitlab export`) give the
  observations and rewards gaitlab recorded, exactly;
- the vector env's environments are the single env's, whatever the thread
  count, and reset themselves in the step that ends an episode;
- load_policy acts as the archive's own record says.
"""
import os
import sys

import numpy as np
from gymnasium.utils.env_checker import check_env

import gaitlab


def env_checker_passes():
    for generator in (True, False):
        check_env(gaitlab.make(generator=generator), skip_render_check=True)
    env = gaitlab.make(episode_steps=5, reward="etg", layer="etgrl")
    env.reset(seed=0)
    # A reset puts the robot back at the origin, standing.
    x, y, z = env.base_position()
    assert abs(x) < 0.05 and abs(y) < 0.05 and 0.15 < z < 0.4, (x, y, z)
    for _ in range(5):
        _, _, terminated, truncated, info = env.step(env.action_space.sample())
    assert truncated or terminated, "episode_steps=5 ends the episode"
    assert info["end"] in ("time_limit", "tilt", "base_too_low", "foot_above_base",
                           "heading", "stuck"), info
    assert set(info["terms"]) == set(gaitlab.TERMS), info


def bitwise_equal_to_gaitlab(npz, job):
    z = np.load(npz)
    env = gaitlab.make(job=job)
    obs, _ = env.reset()
    assert np.array_equal(obs, z["check.obs"][0]), "the start"
    n = len(z["check.t"])
    for k in range(n):
        obs, reward, terminated, truncated, _ = env.step(z["check.action"][k])
        assert reward == z["check.reward"][k], (k, reward, z["check.reward"][k])
        if k + 1 < n:
            assert np.array_equal(obs, z["check.obs"][k + 1]), f"step {k}"
    print(f"bitwise: {n} steps equal")


def vector_env_is_the_single_env():
    actions = np.random.default_rng(7).uniform(-1, 1, (40, 3, 12))
    runs = []
    for threads in (1, 2):
        v = gaitlab.make_vec(3, threads=threads, episode_steps=15)
        obs, _ = v.reset(seed=11)
        trace = [obs]
        ends = 0
        for a in actions:
            obs, reward, terminated, truncated, info = v.step(a)
            trace += [obs, reward]
            assert info["final_obs"].shape == (3,)
            for i in range(3):
                done = bool(terminated[i] or truncated[i])
                assert (info["final_obs"][i] is not None) == done, (i, info)
                if done:
                    ends += 1
                    assert info["final_obs"][i].shape == (gaitlab.OBS_DIM,) and info["end"][i]
        assert ends >= 3, "every env's episode of 15 steps ended within 40"
        runs.append(trace)
    assert all(np.array_equal(a, b) for a, b in zip(*runs)), "1 thread against 2"
    # Environment 0 of the vector is a single env seeded env_seed(11, 0):
    # with no training-start noise, every env starts alike, so its first
    # 15 steps are the single env's.
    single = gaitlab.make(episode_steps=15)
    s, _ = single.reset(seed=0)
    assert np.array_equal(s, runs[0][0][0])
    for k in range(14):
        s, r, *_ = single.step(actions[k][0])
        assert np.array_equal(s, runs[0][1 + 2 * k][0]) and r == runs[0][2 + 2 * k][0], k


def load_policy_acts_as_recorded(job, npz):
    policy = gaitlab.load_policy(job, os.environ["GAITLAB"])
    z = np.load(npz)
    for o, t, q in zip(z["check.obs"], z["check.t"], z["check.targets"]):
        assert np.abs(policy.targets(o, t) - q).max() < 1e-6


if __name__ == "__main__":
    npz, job = sys.argv[1:3]
    env_checker_passes()
    bitwise_equal_to_gaitlab(npz, job)
    vector_env_is_the_single_env()
    load_policy_acts_as_recorded(job, npz)
    print("python package: all claims hold")
