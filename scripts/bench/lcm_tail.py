#!/usr/bin/env python3
"""Summarizes the tail of `sgad-bench lcm --samples FILE`: per client count, receive mode
and chunk URL, the overhead (end-to-end minus compute) median and p99 over all timed
requests, the worst rounds (their largest overhead and median time from chunk published to
received), and the p99 without the single worst round.

Usage: scripts/bench/lcm_tail.py SAMPLES.jsonl [--worst K]
"""
import argparse
import json
import statistics
import sys
from collections import defaultdict


def quantile(values, q):
    """The q-quantile by nearest rank, as sgad-bench computes it (common/stats)."""
    v = sorted(values)
    if not v:
        raise ValueError("no values")
    return v[min(len(v) - 1, int(q * (len(v) - 1) + 0.5))]


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("samples")
    parser.add_argument("--worst", type=int, default=3, help="worst rounds to list")
    args = parser.parse_args(argv)
    groups = defaultdict(list)
    with open(args.samples) as f:
        for n, line in enumerate(f, 1):
            try:
                s = json.loads(line)
                key = (s["clients"], s["receive"], s["publish_lanes"], s["chunk_url"], s.get("send", "lcm"))
                groups[key].append(s)
            except (ValueError, KeyError) as e:
                sys.exit(f"lcm_tail.py: {args.samples}:{n}: not a sample line ({e})")
    for key, samples in sorted(groups.items()):
        overhead = lambda s: s["end_to_end_us"] - s["compute_us"]
        rounds = defaultdict(list)
        for s in samples:
            rounds[s["round"]].append(s)
        worst = sorted(rounds, key=lambda r: -max(overhead(s) for s in rounds[r]))
        rest = [overhead(s) for r in worst[1:] for s in rounds[r]]
        out = {
            "clients": key[0], "receive": key[1], "send": key[4], "publish_lanes": key[2], "chunk_url": key[3],
            "requests": len(samples), "rounds": len(rounds),
            "overhead_median_us": round(quantile([overhead(s) for s in samples], 0.5), 1),
            "overhead_p99_us": round(quantile([overhead(s) for s in samples], 0.99), 1),
            "overhead_p99_without_worst_round_us": round(quantile(rest, 0.99), 1) if rest else None,
            "worst_rounds": [
                {"round": r,
                 "max_overhead_us": round(max(overhead(s) for s in rounds[r]), 1),
                 "median_to_client_us": statistics.median(s["to_client_us"] for s in rounds[r])}
                for r in worst[: args.worst]],
            "median_round_to_client_us": statistics.median(
                statistics.median(s["to_client_us"] for s in rounds[r]) for r in rounds),
        }
        print(json.dumps(out))


if __name__ == "__main__":
    main(sys.argv[1:])
