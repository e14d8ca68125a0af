#!/usr/bin/env python3
"""The torch side of `gaitlab bench learners --torch`: the same PPO update and
SAC update as gaitlab's (src/rl/ppo/, src/rl/sac/), on the same sizes, in
plain torch on the CPU. A benchmark dependency only (torch from the package
index), never in CI or in the product.

PPO: actor and critic 49 -> 256 -> 256 -> {12, 1}, tanh, a state-independent
log-std; a batch of 2048 random transitions; 10 epochs of shuffled minibatches;
clipped surrogate (0.2), clipped value loss (0.2, coefficient 0.5), no entropy
term, per-minibatch advantage normalisation, one Adam (3e-4, eps 1e-5) over
all parameters, gradient-norm clip 0.5 (CleanRL's update, as gaitlab's).

SAC: actor 49 -> 256 -> 256 -> 24 (mean, log-std clamped to [-20, 2]),
squashed Gaussian; twin critics 61 -> 256 -> 256 -> 1 and their Polyak
targets (0.005), ReLU; fixed alpha 0.2; gamma 0.99; Adam 3e-4 for the critics
(one optimiser for both) and the actor; batch 256 sampled from 10 000 stored
random transitions (ETG-RL's settings, as gaitlab's).

Prints one JSON line per measurement, best of --repeats:
    {"learner": "ppo", "threads": 1, "minibatch": 64, "samples_per_s": ...}
    {"learner": "sac", "threads": 1, "batch": 256, "updates_per_s": ...}

    python3 tests/torch/learners.py --threads 1 --repeats 3
"""
import argparse
import json
import math
import time

import torch
import torch.nn as nn

OBS, ACT = 49, 12


def mlp(sizes, act):
    layers = []
    for i in range(len(sizes) - 1):
        layers.append(nn.Linear(sizes[i], sizes[i + 1]))
        if i < len(sizes) - 2:
            layers.append(act())
    return nn.Sequential(*layers)


def ppo_update(batch, minibatch, epochs, gen):
    actor = mlp([OBS, 256, 256, ACT], nn.Tanh)
    critic = mlp([OBS, 256, 256, 1], nn.Tanh)
    log_std = nn.Parameter(torch.zeros(ACT))
    params = list(actor.parameters()) + list(critic.parameters()) + [log_std]
    opt = torch.optim.Adam(params, lr=3e-4, eps=1e-5)
    u = lambda *s: torch.rand(*s, generator=gen) * 2 - 1  # noqa: E731
    obs, act, logp_old, val_old, adv, ret = u(batch, OBS), u(batch, ACT), u(batch), u(batch), u(batch), u(batch)
    half_log_2pi = 0.5 * math.log(2 * math.pi)
    start = time.perf_counter()
    for _ in range(epochs):
        perm = torch.randperm(batch, generator=gen)
        for k in range(0, batch, minibatch):
            idx = perm[k:k + minibatch]
            mean = actor(obs[idx])
            z = (act[idx] - mean) / log_std.exp()
            logp = (-0.5 * z * z - log_std - half_log_2pi).sum(-1)
            ratio = (logp - logp_old[idx]).exp()
            a = adv[idx]
            a = (a - a.mean()) / (a.std() + 1e-8)
            pg = torch.max(-a * ratio, -a * ratio.clamp(0.8, 1.2)).mean()
            v = critic(obs[idx]).squeeze(-1)
            v_clipped = val_old[idx] + (v - val_old[idx]).clamp(-0.2, 0.2)
            vl = 0.5 * torch.max((v - ret[idx]) ** 2, (v_clipped - ret[idx]) ** 2).mean()
            loss = pg + 0.5 * vl
            opt.zero_grad()
            loss.backward()
            nn.utils.clip_grad_norm_(params, 0.5)
            opt.step()
    return batch * epochs / (time.perf_counter() - start)


def sac_updates(n_updates, batch, gen):
    actor = mlp([OBS, 256, 256, 2 * ACT], nn.ReLU)
    q1, q2 = mlp([OBS + ACT, 256, 256, 1], nn.ReLU), mlp([OBS + ACT, 256, 256, 1], nn.ReLU)
    q1t, q2t = mlp([OBS + ACT, 256, 256, 1], nn.ReLU), mlp([OBS + ACT, 256, 256, 1], nn.ReLU)
    q1t.load_state_dict(q1.state_dict())
    q2t.load_state_dict(q2.state_dict())
    q_opt = torch.optim.Adam(list(q1.parameters()) + list(q2.parameters()), lr=3e-4)
    a_opt = torch.optim.Adam(actor.parameters(), lr=3e-4)
    n = 10_000
    u = lambda *s: torch.rand(*s, generator=gen) * 2 - 1  # noqa: E731
    buf_obs, buf_act, buf_next = u(n, OBS), u(n, ACT), u(n, OBS)
    buf_rew, buf_done = torch.full((n,), 0.1), torch.zeros(n)
    alpha, gamma, tau = 0.2, 0.99, 0.005

    def sample(o):
        out = actor(o)
        mean, log_std = out[:, :ACT], out[:, ACT:].clamp(-20, 2)
        std = log_std.exp()
        eps = torch.randn(mean.shape, generator=gen)
        pre = mean + std * eps
        logp = (-0.5 * eps * eps - log_std - 0.5 * math.log(2 * math.pi)).sum(-1)
        logp = logp - (2 * (math.log(2) - pre - nn.functional.softplus(-2 * pre))).sum(-1)
        return torch.tanh(pre), logp

    start = time.perf_counter()
    for _ in range(n_updates):
        idx = torch.randint(0, n, (batch,), generator=gen)
        o, a, r, o2, d = buf_obs[idx], buf_act[idx], buf_rew[idx], buf_next[idx], buf_done[idx]
        with torch.no_grad():
            a2, logp2 = sample(o2)
            x2 = torch.cat([o2, a2], 1)
            soft = torch.min(q1t(x2), q2t(x2)).squeeze(-1) - alpha * logp2
            y = r + gamma * (1 - d) * soft
        x = torch.cat([o, a], 1)
        q_loss = ((q1(x).squeeze(-1) - y) ** 2).mean() + ((q2(x).squeeze(-1) - y) ** 2).mean()
        q_opt.zero_grad()
        q_loss.backward()
        q_opt.step()
        new_a, logp = sample(o)
        xn = torch.cat([o, new_a], 1)
        a_loss = (alpha * logp - torch.min(q1(xn), q2(xn)).squeeze(-1)).mean()
        a_opt.zero_grad()
        a_loss.backward()
        a_opt.step()
        with torch.no_grad():
            for net, tgt in ((q1, q1t), (q2, q2t)):
                for p, pt in zip(net.parameters(), tgt.parameters()):
                    pt.mul_(1 - tau).add_(tau * p)
    return n_updates / (time.perf_counter() - start)


def product_gflops(repeats):
    """The hidden layer's product alone (512 x 256 times 256 x 256), for the
    bench's ceiling line: GFLOP/s, best of `repeats` runs of 200 products."""
    a, b = torch.randn(512, 256), torch.randn(256, 256)
    best = 0.0
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(200):
            a @ b
        best = max(best, 200 * 2 * 512 * 256 * 256 / (time.perf_counter() - start) / 1e9)
    return best


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--minibatches", default="64,512")
    ap.add_argument("--sac-updates", type=int, default=200)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    gen = torch.Generator().manual_seed(0)
    for mb in [int(x) for x in args.minibatches.split(",")]:
        best = max(ppo_update(2048, mb, 10, gen) for _ in range(args.repeats))
        print(json.dumps({"learner": "ppo", "threads": args.threads, "minibatch": mb,
                          "samples_per_s": best, "torch": torch.__version__}), flush=True)
    best = max(sac_updates(args.sac_updates, 256, gen) for _ in range(args.repeats))
    print(json.dumps({"learner": "sac", "threads": args.threads, "batch": 256,
                      "updates_per_s": best, "torch": torch.__version__}), flush=True)
    print(json.dumps({"learner": "product", "threads": args.threads, "shape": "512x256x256",
                      "gflops": product_gflops(args.repeats), "torch": torch.__version__}), flush=True)


if __name__ == "__main__":
    main()
