#!/usr/bin/env python3
"""Configuration hashes of the committed sweeps against the ones the current build computes.

A sweep resumes only the episodes whose (run, config) pair the current sgad-rollout plans;
an episode carrying a hash the code no longer computes is run again. This script finds
such sweeps, checks re-runs against them, and relabels them once they are proven equal.

  rehash.py check [--build DIR] [FIG ...]
      for every committed sweep results/paper/FIG/runs/GROUP/, the hash each run label
      carries in episodes.jsonl and results.jsonl against the one `sgad-rollout
      --print-hashes` prints for the figure's current config (paper.py plan); prints one
      line per (sweep, run) and exits 1 if any disagree
  rehash.py compare FIG --check DIR
      the episodes of DIR/FIG/episodes.jsonl (a re-run, e.g. `paper.sh FIG --episodes 2`)
      against the committed ones (results/paper/FIG/runs/*/episodes.jsonl, the first line
      of each seed) on (group, run, seed), whatever hash either carries:
      steps, score, success, held_steps and late_chunks must be equal; exits 1 if any
      differs or none was compared
  rehash.py rewrite FIG/GROUP [--build DIR] [--run LABEL ...]
      replaces, in that sweep's episodes.jsonl and results.jsonl and in the figure's merged
      FIG/episodes.jsonl and results.jsonl (lines of that group), each disagreeing run's old
      hash with the current one (only the runs named with --run, if given); every other
      byte stays; prints the old -> new mapping

Run from anywhere; paths are the repository's. Standard library only.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
RESULTS = os.path.join(REPO, "results", "paper")
FIELDS = ("steps", "score", "success", "held_steps", "late_chunks")


def read_jsonl(path):
    out = []
    if not os.path.isfile(path):
        return out
    with open(path) as f:
        for line in f:
            if line.strip():
                out.append(json.loads(line))
    return out


def committed_sweeps(figs):
    """[(fig, group)] of every results/paper/FIG/runs/GROUP/ with an episodes.jsonl."""
    out = []
    for fig in sorted(os.listdir(RESULTS)):
        runs = os.path.join(RESULTS, fig, "runs")
        if (figs and fig not in figs) or not os.path.isdir(runs):
            continue
        for group in sorted(os.listdir(runs)):
            if os.path.isfile(os.path.join(runs, group, "episodes.jsonl")):
                out.append((fig, group))
    return out


def head_hashes(fig, build):
    """{group: {run label: hash}} as the current sgad-rollout plans the figure's configs."""
    rollout = os.path.join(build, "bin", "sgad-rollout")
    if not os.access(rollout, os.X_OK):
        sys.exit("rehash.py: no %s: build first (or give --build)" % rollout)
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        plan = subprocess.run([sys.executable, os.path.join(HERE, "paper.py"), "plan", fig, "--root", tmp,
                               "--config-dir", tmp], cwd=REPO, check=True, capture_output=True, text=True)
        for line in plan.stdout.splitlines():
            if not line.startswith("RUN "):
                continue
            config = line[4:]
            group = os.path.splitext(os.path.basename(config))[0]
            p = subprocess.run([rollout, "--config", config, "--print-hashes"], cwd=REPO, check=True,
                               capture_output=True, text=True)
            out[group] = {j["run"]: j["config"] for j in map(json.loads, p.stdout.splitlines())}
    return out


def committed_pairs(fig, group):
    """{run label: {hash: (episodes, results lines)}} of one committed sweep."""
    d = os.path.join(RESULTS, fig, "runs", group)
    out = {}
    for name, i in (("episodes.jsonl", 0), ("results.jsonl", 1)):
        for j in read_jsonl(os.path.join(d, name)):
            counts = out.setdefault(j["run"], {}).setdefault(j.get("config", ""), [0, 0])
            counts[i] += 1
    return out


def check(figs, build):
    bad = 0
    cache = {}
    for fig, group in committed_sweeps(figs):
        if fig not in cache:
            cache[fig] = head_hashes(fig, build)
        head = cache[fig].get(group)
        for run, by_hash in sorted(committed_pairs(fig, group).items()):
            for old, (n_eps, n_res) in sorted(by_hash.items()):
                new = None if head is None else head.get(run)
                if new is None:
                    verdict = "NOT PLANNED (the current spec has no such run)"
                    bad += 1
                elif new == old:
                    verdict = "same"
                else:
                    verdict = "DIFFERS: now %s" % new
                    bad += 1
                print("%s/%s %s %s (%d episodes, %d results lines): %s" %
                      (fig, group, run, old or "(no hash)", n_eps, n_res, verdict))
    print("%d (sweep, run, hash) entries disagree with the current build" % bad)
    return 1 if bad else 0


def compare(fig, check_root):
    key = lambda e: (e.get("group"), e["run"], e["seed"])
    ref = {}  # every committed episode, also of runs not finished (not in the merged file)
    for f, group in committed_sweeps([fig]):
        for e in read_jsonl(os.path.join(RESULTS, f, "runs", group, "episodes.jsonl")):
            ref.setdefault(key(dict(e, group=group)), e)
    same = differ = absent = 0
    for e in read_jsonl(os.path.join(check_root, fig, "episodes.jsonl")):
        r = ref.get(key(e))
        if r is None:
            absent += 1
            continue
        equal = all(r.get(f) == e.get(f) for f in FIELDS)
        same += equal
        differ += not equal
        print("%s %s/%s seed %s: committed (%s) steps %s score %r, now (%s) steps %s score %r" %
              ("SAME   " if equal else "DIFFERS", e.get("group"), e["run"], e["seed"], r.get("config"),
               r.get("steps"), r.get("score"), e.get("config"), e.get("steps"), e.get("score")))
    print("%s: %d episodes bit-identical to the committed ones, %d differ, %d not committed" %
          (fig, same, differ, absent))
    return 1 if differ or not same else 0


def replace_hash(path, group, mapping):
    """Rewrites `path` in place: on lines whose run is in `mapping` (and, if `group` is not
    None, whose group is `group`), the old hash becomes the new one. Returns lines changed."""
    if not os.path.isfile(path):
        return 0
    with open(path) as f:
        lines = f.read().split("\n")
    changed = 0
    for i, line in enumerate(lines):
        if not line.strip():
            continue
        j = json.loads(line)
        if group is not None and j.get("group") != group:
            continue
        old_new = mapping.get(j.get("run"))
        if old_new is None or j.get("config") != old_new[0]:
            continue
        old, new = old_new
        hits = [s for s in ('"config":"%s"' % old, '"config": "%s"' % old) if s in line]
        if len(hits) != 1 or line.count(hits[0]) != 1:
            sys.exit("rehash.py: %s line %d: cannot find the hash %s once" % (path, i + 1, old))
        lines[i] = line.replace(hits[0], hits[0].replace(old, new))
        if json.loads(lines[i]) != dict(j, config=new):
            sys.exit("rehash.py: %s line %d: rewrite changed more than the hash" % (path, i + 1))
        changed += 1
    with open(path, "w") as f:
        f.write("\n".join(lines))
    return changed


def rewrite(sweep, build, only):
    fig, _, group = sweep.partition("/")
    if not group or not os.path.isdir(os.path.join(RESULTS, fig, "runs", group)):
        sys.exit("rehash.py: rewrite: no committed sweep results/paper/%s/runs/%s" % (fig, group))
    head = head_hashes(fig, build).get(group)
    if head is None:
        sys.exit("rehash.py: rewrite: the current spec of %s plans no group %s" % (fig, group))
    mapping = {}
    for run, by_hash in committed_pairs(fig, group).items():
        if only and run not in only:
            continue
        if run not in head:
            sys.exit("rehash.py: rewrite: %s/%s: the current spec plans no run %s" % (fig, group, run))
        olds = [h for h in by_hash if h != head[run]]
        if len(olds) > 1:
            sys.exit("rehash.py: rewrite: %s/%s %s carries several old hashes %s" % (fig, group, run, olds))
        if olds:
            mapping[run] = (olds[0], head[run])
    missing = sorted(set(only) - set(committed_pairs(fig, group)))
    if missing:
        sys.exit("rehash.py: rewrite: %s/%s has no committed run %s" % (fig, group, ", ".join(missing)))
    d = os.path.join(RESULTS, fig, "runs", group)
    counts = {p: replace_hash(p, g, mapping) for p, g in (
        (os.path.join(d, "episodes.jsonl"), None), (os.path.join(d, "results.jsonl"), None),
        (os.path.join(RESULTS, fig, "episodes.jsonl"), group), (os.path.join(RESULTS, fig, "results.jsonl"), group))}
    for run, (old, new) in sorted(mapping.items()):
        print("%s/%s %s: %s -> %s" % (fig, group, run, old, new))
    for p, n in counts.items():
        print("  %s: %d lines" % (os.path.relpath(p, REPO), n))
    if not mapping:
        print("%s/%s: every run already carries the current hash" % (fig, group))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("command", choices=["check", "compare", "rewrite"])
    ap.add_argument("what", nargs="*", help="check: figures; compare: FIG; rewrite: FIG/GROUP")
    ap.add_argument("--build", default=os.path.join(REPO, "build"))
    ap.add_argument("--check", help="compare: the root of the re-run (e.g. BUILD/paper_check)")
    ap.add_argument("--run", action="append", default=[], help="rewrite: only this run label (repeatable)")
    a = ap.parse_args()
    build = os.path.abspath(a.build)
    if a.command == "check":
        sys.exit(check(a.what, build))
    if len(a.what) != 1:
        ap.error("%s takes one %s" % (a.command, "FIG" if a.command == "compare" else "FIG/GROUP"))
    if a.command == "compare":
        if not a.check:
            ap.error("compare needs --check DIR")
        sys.exit(compare(a.what[0], a.check))
    rewrite(a.what[0], build, a.run)


if __name__ == "__main__":
    main()
