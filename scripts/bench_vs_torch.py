#!/usr/bin/python3
"""sgad-bench policy against its PyTorch peer (scripts/bench_torch.py), interleaved.

Each round runs `sgad-bench policy --json` (DDIM, one thread, the checkpoint, batch 1 and
16: FMA peak, then sampling) and then bench_torch.py with the same checkpoint, scheduler,
batch sizes and repetitions, passing it the peak just measured; machine load thus hits
both alike. Prints every line of every round, then one summary line per batch size with
the medians over rounds, the ratio torch / sgad of the median latencies, and the load
average seen (1-minute, at start and end).

Usage: bench_vs_torch.py [--rounds 5] [--reps 20] [--checkpoint models/pusht_strong.h5]
                         [--bench build/bin/sgad-bench] [--batch 1 --batch 16]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))


def lines(cmd):
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return [json.loads(l) for l in out.splitlines() if l.startswith("{")]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--reps", type=int, default=20)
    ap.add_argument("--checkpoint", default=os.path.join(HERE, "..", "models", "pusht_strong.h5"))
    ap.add_argument("--bench", default=os.path.join(HERE, "..", "build", "bin", "sgad-bench"))
    ap.add_argument("--batch", type=int, action="append")
    args = ap.parse_args()
    batches = args.batch or [1, 16]
    if args.rounds < 1:
        sys.exit("bench_vs_torch.py: --rounds must be >= 1")
    load_start = os.getloadavg()[0]
    ours, theirs, peaks = {b: [] for b in batches}, {b: [] for b in batches}, []
    for r in range(args.rounds):
        cmd = [args.bench, "policy", "--json", "--checkpoint", args.checkpoint, "--scheduler", "ddim",
               "--threads", "1", "--skip-training", "--reps", str(args.reps)]
        for b in batches:
            cmd += ["--batch", str(b)]
        sgad = lines(cmd)
        peak = next(l for l in sgad if l["bench"] == "fma_peak")
        peaks.append(peak["gflops"])
        cmd = [sys.executable, os.path.join(HERE, "bench_torch.py"), "--checkpoint", args.checkpoint,
               "--reps", str(args.reps), "--threads", "1", "--peak-gflops", str(peak["gflops"])]
        for b in batches:
            cmd += ["--batch", str(b)]
        torch = lines(cmd)
        for l in sgad + torch:
            l["round"] = r
            print(json.dumps(l), flush=True)
            if l["bench"] == "policy":
                (ours if l["impl"] == "sgad" else theirs)[l["batch"]].append(l)
    load_end = os.getloadavg()[0]
    med = lambda rows, key: statistics.median(x[key] for x in rows)
    for b in batches:
        s_us, t_us = med(ours[b], "median_us"), med(theirs[b], "median_us")
        print(json.dumps({
            "bench": "policy_vs_torch", "scheduler": "ddim", "batch": b, "rounds": args.rounds,
            "isa": ours[b][0]["isa"], "peak_gflops": round(statistics.median(peaks), 3),
            "sgad_median_us": s_us, "torch_median_us": t_us, "torch_over_sgad": round(t_us / s_us, 3),
            "sgad_gflops": med(ours[b], "gflops"), "torch_gflops": med(theirs[b], "gflops"),
            "sgad_peak_fraction": med(ours[b], "peak_fraction"),
            "loadavg_start": round(load_start, 2), "loadavg_end": round(load_end, 2)}), flush=True)


if __name__ == "__main__":
    main()
