#!/usr/bin/python3
"""PPO update throughput in PyTorch on the CPU, the same algorithm and sizes as bench/nn/update_bench.cpp.

Usage: torch_update.py [hidden=512,256,128] [minibatch=4096] [minibatches=4] [epochs=1] [obs=48] [actions=16] [threads=2]
Run it with Debian's own python3 (python3-torch, libopenblas0-pthread), not a pyenv one.
"""
import os
import sys
import time

# OpenBLAS keeps its own pool: bound it too, before torch loads it.
_threads = sys.argv[7] if len(sys.argv) > 7 else "2"
os.environ["OPENBLAS_NUM_THREADS"] = _threads
os.environ["OMP_NUM_THREADS"] = _threads

import torch  # noqa: E402
from torch import nn  # noqa: E402


def mlp(inputs, hidden, outputs):
    layers, prev = [], inputs
    for h in hidden:
        layers += [nn.Linear(prev, h), nn.ELU()]
        prev = h
    layers.append(nn.Linear(prev, outputs))
    return nn.Sequential(*layers)


def main():
    args = sys.argv[1:]
    hidden = [int(x) for x in (args[0] if len(args) > 0 else "512,256,128").split(",")]
    minibatch = int(args[1]) if len(args) > 1 else 4096
    minibatches = int(args[2]) if len(args) > 2 else 4
    epochs = int(args[3]) if len(args) > 3 else 1
    obs_dim = int(args[4]) if len(args) > 4 else 48
    act_dim = int(args[5]) if len(args) > 5 else 16
    threads = int(args[6]) if len(args) > 6 else 2
    torch.set_num_threads(threads)
    torch.manual_seed(1)

    actor, critic = mlp(obs_dim, hidden, act_dim), mlp(obs_dim, hidden, 1)
    std = nn.Parameter(torch.ones(act_dim))
    params = list(actor.parameters()) + list(critic.parameters()) + [std]
    opt = torch.optim.Adam(params, lr=1e-3)
    n = minibatch * minibatches
    obs = torch.rand(n, obs_dim) * 2 - 1
    with torch.no_grad():
        mu_old = actor(obs)
        v_old = critic(obs).squeeze(-1)
        dist = torch.distributions.Normal(mu_old, std.expand_as(mu_old))
        actions = dist.sample()
        logp_old = dist.log_prob(actions).sum(-1)
    sigma_old = std.detach().expand_as(mu_old)
    adv = torch.randn(n)
    ret = torch.randn(n)
    clip, lr, desired_kl = 0.2, 1e-3, 0.01

    def update():
        nonlocal lr
        perm = torch.randperm(n)
        for _ in range(epochs):
            for b in range(minibatches):
                idx = perm[b * minibatch:(b + 1) * minibatch]
                mu = actor(obs[idx])
                value = critic(obs[idx]).squeeze(-1)
                sigma = std.expand_as(mu)
                d = torch.distributions.Normal(mu, sigma)
                logp = d.log_prob(actions[idx]).sum(-1)
                entropy = d.entropy().sum(-1)
                with torch.inference_mode():
                    kl = torch.sum(torch.log(sigma / sigma_old[idx] + 1e-5)
                                   + (sigma_old[idx] ** 2 + (mu_old[idx] - mu) ** 2) / (2 * sigma ** 2) - 0.5, -1).mean()
                    if kl > 2 * desired_kl:
                        lr = max(1e-5, lr / 1.5)
                    elif 0 < kl < desired_kl / 2:
                        lr = min(1e-2, lr * 1.5)
                    for g in opt.param_groups:
                        g["lr"] = lr
                ratio = torch.exp(logp - logp_old[idx])
                a = adv[idx]
                surrogate = torch.max(-a * ratio, -a * torch.clamp(ratio, 1 - clip, 1 + clip)).mean()
                vc = v_old[idx] + (value - v_old[idx]).clamp(-clip, clip)
                value_loss = torch.max((value - ret[idx]) ** 2, (vc - ret[idx]) ** 2).mean()
                loss = surrogate + value_loss - 0.01 * entropy.mean()
                opt.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(params, 1.0)
                opt.step()

    update()  # warm-up
    s, cpu = 1e30, 0.0
    for _ in range(5):  # the fastest of several: on a shared machine the others measure the neighbours
        t0, c0 = time.perf_counter(), time.process_time()
        update()
        w = time.perf_counter() - t0
        if w < s:
            s, cpu = w, time.process_time() - c0
    print(f"torch {torch.__version__} hidden {'-'.join(map(str, hidden))} obs {obs_dim} actions {act_dim} "
          f"minibatch {minibatch} x {minibatches} epochs {epochs} threads {threads}: update {s:.3f} s, "
          f"{minibatch * minibatches * epochs / s:.0f} samples/s per epoch pass (cpu {cpu:.3f} s)")


if __name__ == "__main__":
    main()
