#!/usr/bin/python3
"""PyTorch CPU peer of `sgad-bench policy`: the same checkpoint, network and DDIM scheduler.

Loads an sgad residual-MLP checkpoint with h5py (layout: docs/checkpoint.md; forward pass
as docs/checkpoint_forward.py), samples chunks with DDIM (eta 0, x0 clipped to [-1, 1], the
checkpoint's diffusion settings) in torch on the CPU with one thread, and prints one JSON
line per batch size with the fields of `sgad-bench policy --json`:
bench, impl, scheduler, steps, evaluations, batch, median_us, p99_us, gflops, peak_fraction
(the last only with --peak-gflops, the FMA peak measured by sgad-bench in the same run).

Usage: bench_torch.py [--checkpoint models/pusht_strong.h5] [--batch 1 --batch 16]
                      [--reps 20] [--threads 1] [--peak-gflops G] [--verify]
"""
import argparse
import json
import math
import os
import sys
import time

import h5py
import numpy as np
import yaml

torch = F = None  # imported in main(), after the BLAS thread count is set


def load(path):
    with h5py.File(path, "r") as f:
        config = yaml.safe_load(f.attrs["config"])
        ema = f["ema"]
        tensors = {}
        ema.visititems(lambda name, obj: tensors.__setitem__(name, obj[()])
                       if isinstance(obj, h5py.Dataset) else None)
    return config["policy"], tensors


class Network:
    """The residual FiLM MLP of model/mlp_denoiser.h in torch (float32)."""

    def __init__(self, tensors):
        self.w = {k: torch.from_numpy(np.ascontiguousarray(v, dtype=np.float32)) for k, v in tensors.items()}
        self.blocks = len({k.split("/")[1] for k in tensors if k.startswith("blocks/")})
        half = self.w["time/fc1/weight"].shape[1] // 2
        self.freq = torch.exp(-math.log(10000) * torch.arange(half, dtype=torch.float32) / (half - 1))
        # Multiply-adds per sample: every weight is used once per column.
        self.macs = sum(v.numel() for k, v in self.w.items() if k.endswith("/weight"))

    def lin(self, name, x):
        # Samples are rows here (x: B x in), so y = x W^T + b is one addmm.
        return torch.addmm(self.w[name + "/bias"], x, self.w[name + "/weight"].t())

    def forward(self, x, obs, level):
        """x: (B, A*H), obs: (B, O*To), level: (B,) -> (B, A*H)."""
        arg = level[:, None] * self.freq[None, :]
        emb = torch.cat([torch.sin(arg), torch.cos(arg)], dim=1)
        t = self.lin("time/fc2", F.mish(self.lin("time/fc1", emb)))
        cond = F.mish(torch.cat([t, obs], dim=1))
        h = self.lin("input", x)
        width = h.shape[1]
        for k in range(self.blocks):
            film = self.lin(f"blocks/{k}/film", cond)
            a = F.mish(self.lin(f"blocks/{k}/fc1", h))
            f = (1 + film[:, :width]) * a + film[:, width:]
            h = h + F.mish(self.lin(f"blocks/{k}/fc2", f))
        return self.lin("output", h)


def alpha_bars(diffusion):
    n = diffusion["num_train_steps"]
    if diffusion["beta_schedule"] == "squaredcos_cap_v2":
        ab = lambda t: math.cos((t + 0.008) / 1.008 * math.pi / 2) ** 2
        betas = [min(1 - ab((i + 1) / n) / ab(i / n), 0.999) for i in range(n)]
    else:  # linear
        b0, b1 = diffusion["beta_start"], diffusion["beta_end"]
        betas = [b0 + (i / (n - 1) if n > 1 else 0) * (b1 - b0) for i in range(n)]
    out, prod = [], 1.0
    for b in betas:
        prod *= 1 - b
        out.append(prod)
    return out


class Ddim:
    """model/ddpm.cc's DdimScheduler with eta 0: per step (t, coefficients)."""

    def __init__(self, diffusion, steps):
        n = diffusion["num_train_steps"]
        ab = alpha_bars(diffusion)
        bar = lambda t: ab[t] if t >= 0 else 1.0
        ratio = n // steps
        ts = [(steps - 1 - i) * ratio for i in range(steps)]
        self.clip = diffusion.get("clip_sample", True)
        self.steps = []
        for i, t in enumerate(ts):
            t_prev = ts[i + 1] if i + 1 < steps else -1
            a, a_prev = bar(t), bar(t_prev)
            dir_ = math.sqrt(max(1 - a_prev, 0.0))
            self.steps.append((t, math.sqrt(1 - a), math.sqrt(a), dir_ / math.sqrt(1 - a),
                               math.sqrt(a_prev) - dir_ * math.sqrt(a) / math.sqrt(1 - a)))

    def sample(self, net, obs, generator):
        batch = obs.shape[0]
        x = torch.randn(batch, net.w["output/bias"].shape[0], generator=generator)
        for t, noise, signal, c_xt, c_x0 in self.steps:
            eps = net.forward(x, obs, torch.full((batch,), float(t)))
            x0 = (x - noise * eps) / signal
            if self.clip:
                x0 = x0.clamp(-1.0, 1.0)
            x = c_x0 * x0 + c_xt * x
        return x


def verify(net, tensors):
    """Largest difference of the torch forward from a float64 numpy forward."""
    rng = np.random.default_rng(0)
    dim, cond = tensors["input/weight"].shape[1], tensors["blocks/0/film/weight"].shape[1] - \
        tensors["time/fc2/weight"].shape[0]
    x, obs, level = rng.standard_normal((5, dim)), rng.standard_normal((5, cond)), rng.integers(0, 100, 5)
    P = {k: v.astype(np.float64) for k, v in tensors.items()}
    lin = lambda n, v: v @ P[n + "/weight"].T + P[n + "/bias"]
    mish = lambda v: v * np.tanh(np.logaddexp(0, v))
    half = P["time/fc1/weight"].shape[1] // 2
    f = np.exp(-np.log(10000) * np.arange(half) / (half - 1))
    emb = np.concatenate([np.sin(level[:, None] * f), np.cos(level[:, None] * f)], axis=1)
    c = mish(np.concatenate([lin("time/fc2", mish(lin("time/fc1", emb))), obs], axis=1))
    h = lin("input", x)
    for k in range(net.blocks):
        film, w = lin(f"blocks/{k}/film", c), h.shape[1]
        h = h + mish(lin(f"blocks/{k}/fc2", (1 + film[:, :w]) * mish(lin(f"blocks/{k}/fc1", h)) + film[:, w:]))
    ref = lin("output", h)
    with torch.inference_mode():
        got = net.forward(torch.tensor(x, dtype=torch.float32), torch.tensor(obs, dtype=torch.float32),
                          torch.tensor(level, dtype=torch.float32)).double().numpy()
    return float(np.abs(got - ref).max())


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--checkpoint", default="models/pusht_strong.h5")
    ap.add_argument("--batch", type=int, action="append")
    ap.add_argument("--reps", type=int, default=20)
    ap.add_argument("--steps", type=int, default=0, help="DDIM steps (0: the checkpoint's ddim_steps)")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--peak-gflops", type=float, default=0.0)
    ap.add_argument("--verify", action="store_true", help="print the forward's error vs float64 numpy first")
    args = ap.parse_args()
    if args.reps < 1 or args.threads < 1:
        sys.exit("bench_torch.py: --reps and --threads must be >= 1")
    # OpenBLAS runs its own thread pool, which torch.set_num_threads does not reach; it
    # must be sized before the library loads. (OPENBLAS_CORETYPE and OPENBLAS_L2_SIZE, if
    # set on this machine, are left as they are.)
    os.environ["OPENBLAS_NUM_THREADS"] = str(args.threads)
    global torch, F
    import torch
    import torch.nn.functional as F
    torch.set_num_threads(args.threads)
    policy, tensors = load(args.checkpoint)
    net = Network(tensors)
    diffusion = policy["scheduler"]["diffusion"]
    steps = args.steps or diffusion["ddim_steps"]
    ddim = Ddim(diffusion, steps)
    cond = tensors["blocks/0/film/weight"].shape[1] - tensors["time/fc2/weight"].shape[0]
    if args.verify:
        print(json.dumps({"bench": "policy_verify", "impl": "torch", "max_abs_error": verify(net, tensors)}))
    for batch in args.batch or [1, 16]:
        obs = torch.zeros(batch, cond)  # mid-range observations, as sgad-bench uses
        gen = torch.Generator().manual_seed(1)
        times = []
        with torch.inference_mode():
            for r in range(-1, args.reps):
                start = time.perf_counter()
                ddim.sample(net, obs, gen)
                if r >= 0:
                    times.append((time.perf_counter() - start) * 1e6)
        times.sort()
        median = times[len(times) // 2]
        p99 = times[min(len(times) - 1, int(0.99 * len(times)))]
        gflops = 2.0 * net.macs * steps * batch / (median * 1e-6) / 1e9
        line = {"bench": "policy", "impl": "torch", "threads": args.threads, "scheduler": "ddim",
                "steps": steps, "evaluations": steps, "batch": batch, "median_us": round(median, 1),
                "p99_us": round(p99, 1), "gflops": round(gflops, 3)}
        if args.peak_gflops > 0:
            line["peak_fraction"] = round(gflops / args.peak_gflops, 4)
        print(json.dumps(line), flush=True)


if __name__ == "__main__":
    main()
