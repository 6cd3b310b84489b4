#!/usr/bin/env python3
"""The paper's experiments: figure specs -> rollout configs -> results, plots, REPORT.md.

Used by scripts/paper.sh (which runs sgad-rollout inside a private network namespace):
  paper.py plan FIG [--episodes N] [--root DIR]      write DIR/FIG/configs/*.yaml (or into
           [--config-dir D]                           D); print
                                                      "RUN <config>" or "SKIP <name>: <why>"
  paper.py collect FIG [--root DIR]                  merge DIR/FIG/runs/*/ into
                                                      DIR/FIG/{results,episodes}.jsonl, plot
                                                      DIR/FIG/FIG.png; fig8 writes best_beta.json
  paper.py report [--root DIR]                       write DIR/REPORT.md from every figure
  paper.py compare FIG --check DIR [--root DIR]      episodes of DIR/FIG against the root's,
                                                      bit for bit on shared (run, config, seed)
Specs are scripts/paper/<fig>.json (see scripts/paper/README.md). Standard library only.
"""
import argparse
import json
import math
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
# The paper's figures, then "realtime" (beyond the paper: samplers under inference delay).
FIGS = ["fig2", "fig3", "fig4", "fig5", "fig6", "fig7", "fig8", "realtime"]
# The beta (the reference's G, selfgad's default beta_scale) Figs. 2-5 use when
# results/paper/fig8/best_beta.json does not exist yet: the best G measured on the main
# job's setting (dynamic PushT, drift 1.5, h = 1; docs/samplers.md, "what decides").
DEFAULT_BEST_BETA = 1000.0


def load_spec(fig):
    with open(os.path.join(HERE, fig + ".json")) as f:
        return json.load(f)


def fnum(v):
    """1.5 -> '1p5' as in sgad-rollout's labels."""
    s = ("%g" % v).replace(".", "p")
    return "m" + s[1:] if s.startswith("-") else s


def best_beta(drift, warn):
    path = os.path.join(REPO, "results", "paper", "fig8", "best_beta.json")
    try:
        with open(path) as f:
            table = json.load(f)["best_beta"]
        key = "%g" % drift
        if key in table:
            return float(table[key])
        nearest = min(table, key=lambda k: abs(float(k) - drift))
        warn("fig8 has no best beta for drift %s; using drift %s's (%s)" % (key, nearest, table[nearest]))
        return float(table[nearest])
    except (OSError, KeyError, ValueError):
        warn("no %s yet: using the default beta G = %g (run `scripts/paper.sh fig8` first)" %
             (os.path.relpath(path, REPO), DEFAULT_BEST_BETA))
        return DEFAULT_BEST_BETA


# The simulators' LCM URL in groups with an added network delay: a group and port other
# than the policy's (scripts/paper.sh runs sgad-rollout with udpm://239.255.76.67:7667).
SIM_URL = "udpm://239.255.76.68:7668?ttl=0"


def yaml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return "%g" % v if isinstance(v, float) else str(v)
    if isinstance(v, list):
        return "[" + ", ".join(yaml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join("%s: %s" % (k, yaml_value(x)) for k, x in v.items()) + "}"
    s = str(v)
    return json.dumps(s) if any(c in s for c in ":{}[],#&*!|>'\"%@`") or s == "" else s


def expand_groups(spec, root, warn):
    """Every rollout config of the figure: (name, group dict with samplers resolved)."""
    out = []
    for g in spec["groups"]:
        for drift in g.get("drift_speeds", [0.0]):
            gg = dict(g)
            gg["drift_speeds"] = [drift]
            samplers = []
            for s in g["samplers"]:
                s = dict(s)
                s.pop("series", None)
                if s.get("beta") == "@best":
                    s["beta"] = best_beta(drift, warn)
                samplers.append(s)
            gg["samplers"] = samplers
            name = g["name"] + ("_d" + fnum(drift) if len(g.get("drift_speeds", [0.0])) > 1 else "")
            out.append((name, gg))
    return out


def plan(fig, episodes, root, config_dir=None):
    spec = load_spec(fig)
    warnings = []
    groups = expand_groups(spec, root, warnings.append)
    for w in sorted(set(warnings)):
        print("WARN " + w)
    cfg_dir = config_dir or os.path.join(root, fig, "configs")
    os.makedirs(cfg_dir, exist_ok=True)
    for name, g in groups:
        n = episodes or g.get("episodes", spec.get("episodes", 100))
        missing = [p for p in (g["checkpoint"], g.get("weak_checkpoint", "")) if p and
                   not os.path.isfile(os.path.join(REPO, p))]
        if missing:
            print("SKIP %s: no model %s (trained elsewhere; this configuration waits for it)" %
                  (name, ", ".join(missing)))
            continue
        fields = {
            "checkpoint": g["checkpoint"],
            "task": g.get("task", "push_t"),
            "sims": g.get("sims", 2),
            "episodes": n,
            "seed": spec.get("seed", 100000),
            "clock": g.get("clock", "lockstep"),
            "samplers": g["samplers"],
            "action_horizons": g.get("action_horizons", [1]),
            "drift_speeds": g["drift_speeds"],
            "sim_overrides": g.get("sim_overrides", []),
            "record": False,
            "resume": True,
            "out_dir": repo_relative(os.path.join(root, fig, "runs", name)),
        }
        if g.get("weak_checkpoint"):
            fields["weak_checkpoint"] = g["weak_checkpoint"]
        if g.get("drift_target"):
            fields["drift_target"] = g["drift_target"]
        if g.get("network_delay_ms"):
            # The simulators on their own group, an sgad-relay delaying every message
            # between it and the policy's (paper.sh's LCM_DEFAULT_URL).
            fields["network_delay_ms"] = float(g["network_delay_ms"])
            fields["sim_url"] = SIM_URL
        path = os.path.join(cfg_dir, name + ".yaml")
        with open(path, "w") as f:
            f.write("# Generated by scripts/paper/paper.py from scripts/paper/%s.json; do not edit.\n" % fig)
            for k, v in fields.items():
                if k == "samplers":
                    f.write("samplers:\n")
                    for s in v:
                        f.write("  - %s\n" % yaml_value(s))
                else:
                    f.write("%s: %s\n" % (k, yaml_value(v)))
        print("RUN " + path)


def repo_relative(path):
    """`path` relative to the repository when inside it (sgad-rollout runs from its root)."""
    rel = os.path.relpath(os.path.abspath(path), REPO)
    return path if rel.startswith("..") else rel


def read_jsonl(path):
    rows = []
    try:
        with open(path) as f:
            for line in f:
                line = line.strip()
                if line:
                    try:
                        rows.append(json.loads(line))
                    except ValueError:
                        pass  # a line cut short; sgad-rollout rewrites it on resume
    except OSError:
        pass
    return rows


def t975(df):
    z = 1.959963984540054
    if df <= 0:
        return float("nan")
    table = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262}
    if df in table:
        return table[df]
    return z + (z ** 3 + z) / (4 * df) + (5 * z ** 5 + 16 * z ** 3 + 3 * z) / (96 * df * df)


def mean_ci(values):
    n = len(values)
    if n == 0:
        return float("nan"), float("nan")
    m = sum(values) / n
    if n < 2:
        return m, float("nan")
    sd = math.sqrt(sum((v - m) ** 2 for v in values) / (n - 1))
    return m, t975(n - 1) * sd / math.sqrt(n)


def wilson(k, n):
    if n == 0:
        return float("nan"), float("nan"), float("nan")
    z = 1.959963984540054
    p = k / n
    c = (p + z * z / (2 * n)) / (1 + z * z / n)
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return p, max(0.0, c - h), min(1.0, c + h)


SPEC_KEYS = ("name", "beta", "series", "num_samples")


def settings_parts(sampler):
    """The run-name parts sgad-rollout gives a sampler's extra settings: "_<initials>-<value>"
    per key other than name, beta and num_samples (true/false as 1/0, '.' as 'p', '_' as 'x')."""
    parts = []
    for k, v in sorted(sampler.items()):
        if k in SPEC_KEYS:
            continue
        text = "1" if v is True else "0" if v is False else str(v)
        text = text.replace(".", "p").replace("_", "x")
        parts.append("_%s-%s" % ("".join(w[0] for w in k.split("_") if w), text))
    return parts


def series_candidate(sampler):
    """(settings parts, series, numeric beta or None) of a spec sampler, for series_for."""
    beta = sampler.get("beta")
    numeric = isinstance(beta, (int, float)) and not isinstance(beta, bool)
    return settings_parts(sampler), sampler.get("series", sampler["name"]), float(beta) if numeric else None


def series_for(candidates, run, default, beta=None):
    """The series of the spec sampler whose settings parts all appear in the run name (the
    one with the most parts: a plain sampler matches only runs without them). A spec
    sampler with a numeric beta matches only runs with that beta, and is preferred over one
    without ("@best" or none) among those with as many parts."""
    best, best_rank = None, None
    tokens = set(run.split("_"))
    has = lambda parts: all(p[1:] in tokens for p in parts)  # whole "_key-value" parts only
    for parts, series, spec_beta in candidates:
        if not has(parts):
            continue
        if spec_beta is not None and (beta is None or abs(float(beta) - spec_beta) > 1e-9 * max(1.0, spec_beta)):
            continue
        rank = (len(parts), spec_beta is not None)
        if best is None or rank > best_rank:
            best, best_rank = (parts, series), rank
    if best is None:
        return default
    # A plain spec sampler must not claim a run with settings of a more specific series.
    if not best[0] and any(parts and has(parts) for parts, _, _ in candidates):
        return default
    return best[1]


def collect(fig, root):
    """Merges the figure's runs; returns the merged rows (one per run)."""
    spec = load_spec(fig)
    fig_dir = os.path.join(root, fig)
    runs_dir = os.path.join(fig_dir, "runs")
    rows, episodes = [], []
    series_of = {}  # (group, sampler, samples) -> [(settings suffix parts, series)]
    for g in spec["groups"]:
        for s in g["samplers"]:
            series_of.setdefault((g["name"], s["name"], s.get("num_samples", 1)), []).append(
                series_candidate(s))
    groups = sorted(os.listdir(runs_dir)) if os.path.isdir(runs_dir) else []
    for name in groups:
        base = next((g for g in spec["groups"] if name == g["name"] or name.startswith(g["name"] + "_d")), None)
        if base is None:
            continue
        eps = read_jsonl(os.path.join(runs_dir, name, "episodes.jsonl"))
        for r in read_jsonl(os.path.join(runs_dir, name, "results.jsonl")):
            mine = [e for e in eps if e.get("run") == r.get("run") and e.get("config") == r.get("config")]
            seen = {}
            for e in mine:
                seen.setdefault(e["seed"], e)
            r["group"] = name
            # "@delay": the configuration's measured mean inference delay (realtime clock)
            r["x"] = r.get("delay_steps_mean", 0.0) if base.get("x") == "@delay" else base.get("x")
            r["series"] = series_for(series_of.get((base["name"], r["sampler"], r["samples"]), []),
                                     r.get("run", ""), r["sampler"], r.get("beta"))
            # The delay as the episodes report it; episodes written before they carried it
            # (their results line then says 0) leave it unknown.
            if seen and all("delay_steps_mean" in e for e in seen.values()):
                r["delay_steps_mean"] = sum(e["delay_steps_mean"] for e in seen.values()) / len(seen)
                r["delay_steps_max"] = max(e.get("delay_steps_max", 0) for e in seen.values())
            else:
                r.pop("delay_steps_mean", None)
                r.pop("delay_steps_max", None)
            r["scores"] = {e["seed"]: e["score"] for e in seen.values()}
            r["successes"] = {e["seed"]: bool(e.get("success")) for e in seen.values()}
            rows.append(r)
            for e in sorted(seen.values(), key=lambda e: e["seed"]):
                episodes.append(dict(e, group=name))
    with open(os.path.join(fig_dir, "results.jsonl"), "w") as f:
        for r in rows:
            out = {k: v for k, v in r.items() if k not in ("scores", "successes")}
            f.write(json.dumps(out) + "\n")
    with open(os.path.join(fig_dir, "episodes.jsonl"), "w") as f:
        for e in episodes:
            f.write(json.dumps(e) + "\n")
    if spec.get("best_beta_series"):
        write_best_beta(fig_dir, rows, spec["best_beta_series"])
    if rows:
        plot(fig, spec, fig_dir, rows)
    return rows


def write_best_beta(fig_dir, rows, series):
    """best_beta.json: per drift speed, the beta of the best mean score among `series`."""
    best = {}
    for r in rows:
        if r["series"] != series:
            continue
        key = "%g" % r["drift"]
        if key not in best or r["score"] > best[key][1]:
            best[key] = (r["beta"], r["score"], r["episodes"])
    if not best:
        return
    with open(os.path.join(fig_dir, "best_beta.json"), "w") as f:
        json.dump({"best_beta": {k: v[0] for k, v in sorted(best.items())},
                   "score": {k: v[1] for k, v in sorted(best.items())},
                   "episodes": {k: v[2] for k, v in sorted(best.items())},
                   "note": "argmax of the mean score over the betas (the reference's G) of series '%s' "
                           "per drift speed, from results/paper/fig8/results.jsonl" % series}, f, indent=1)
        f.write("\n")


def plot(fig, spec, fig_dir, rows):
    p = spec["plot"]
    xkey, panel_key = p["x"], p.get("panels")
    panels = sorted({r[panel_key] for r in rows}) if panel_key else [None]
    # Series in the spec's order (the same colour in every panel), then any other.
    series = []
    for g in spec["groups"]:
        for smp in g["samplers"]:
            name = smp.get("series", smp["name"])
            if name not in series and any(r["series"] == name for r in rows):
                series.append(name)
    for r in rows:
        if r["series"] not in series:
            series.append(r["series"])
    value = p.get("y", "score")
    dat = os.path.join(fig_dir, fig + ".dat")
    categorical = xkey in ("x",) and any(isinstance(r["x"], str) for r in rows)
    # Categories in the spec's group order (low, medium, high), then any other.
    cats = []
    for g in spec["groups"]:
        if isinstance(g.get("x"), str) and g["x"] not in cats and any(r["x"] == g["x"] for r in rows):
            cats.append(g["x"])
    flat = {}  # per panel: (series, y) drawn as horizontal lines
    drawn = set()  # (panel, series) with points
    with open(dat, "w") as f:
        for panel in panels:
            for s in series:
                f.write("# panel %s series %s\n" % (panel, s))
                pts = []
                for r in rows:
                    if r["series"] != s or (panel_key and r[panel_key] != panel):
                        continue
                    x = r[xkey]
                    if (p.get("logx") and not x > 0) or s in p.get("flat_series", []):
                        # e.g. random (beta 0) on a log axis, or an adaptive beta rule (no
                        # single beta): a horizontal line
                        flat.setdefault(panel, []).append((s, mean_ci(list(r["scores"].values()))[0]))
                        continue
                    if categorical:
                        if x not in cats:
                            cats.append(x)
                        x = cats.index(x)
                    if value == "success":
                        y, lo, hi = wilson(sum(r["successes"].values()), len(r["successes"]))
                        err = (y - lo, hi - y)
                    else:
                        y, ci = mean_ci(list(r["scores"].values()))
                        err = (ci, ci)
                    pts.append((x, y, y - err[0], y + err[1]))
                for x, y, lo, hi in sorted(pts):
                    f.write("%s %.6f %.6f %.6f\n" % (x, y, lo, hi))
                if not pts:
                    f.write("nan nan nan nan\n")  # keeps the block numbering; not plotted
                else:
                    drawn.add((panel, s))
                f.write("\n\n")
    gp = os.path.join(fig_dir, fig + ".gp")
    # The script names its files relative to the repository and gnuplot runs there, so a
    # committed .gp names no machine's directories.
    png = os.path.relpath(os.path.join(fig_dir, fig + ".png"), REPO)
    dat_rel = os.path.relpath(dat, REPO)
    n = len(panels)
    with open(gp, "w") as f:
        height = int(p.get("height", 420))
        f.write('set terminal pngcairo size %d,%d noenhanced\n' % (460 * n, height) if have_cairo() else
                'set terminal png size %d,%d noenhanced\n' % (460 * n, height))
        f.write('set output "%s"\n' % png)
        f.write('set multiplot layout 1,%d title "%s"\n' % (n, spec["title"]))
        f.write('set xlabel "%s"\nset ylabel "%s"\nset key %s\nset grid\n' %
                (p["xlabel"], p["ylabel"], p.get("key", "bottom right")))
        f.write('set yrange [%s]\n' % p.get("yrange", "0:1"))
        if p.get("logx"):
            f.write("set logscale x 2\n")
        if categorical:
            f.write("set xtics (%s)\nset xrange [-0.5:%g]\n" %
                    (", ".join('"%s" %d' % (c, i) for i, c in enumerate(cats)), len(cats) - 0.5))
        for i, panel in enumerate(panels):
            if panel_key:
                f.write('set title "%s %g"\n' % (p.get("panel_label", panel_key), panel))
            plots = []
            for j, s in enumerate(series):
                idx = i * len(series) + j
                if (panel, s) not in drawn:
                    continue
                plots.append('"%s" index %d using 1:2:3:4 with yerrorlines title "%s"' % (dat_rel, idx, s))
            for s_name, y in flat.get(panel, []):
                style = "linewidth 2 dashtype 3" if s_name in p.get("flat_series", []) else "dashtype 2"
                plots.append('%f with lines %s title "%s"' % (y, style, s_name))
            f.write("plot " + ", ".join(plots) + "\n")
        f.write("unset multiplot\n")
    try:
        subprocess.run(["gnuplot", os.path.abspath(gp)], check=True, stderr=subprocess.PIPE, cwd=REPO)
    except (OSError, subprocess.CalledProcessError) as e:
        print("paper.py: gnuplot failed for %s (%s); the data is in %s" % (fig, e, dat), file=sys.stderr)


def have_cairo():
    try:
        out = subprocess.run(["gnuplot", "-e", "set terminal"], capture_output=True, text=True)
        return "pngcairo" in (out.stdout + out.stderr)
    except OSError:
        return False


def find_row(rows, sel):
    for r in rows:
        if all(str(r.get(k)) == str(v) if not isinstance(v, float) else r.get(k) == v
               for k, v in sel.items()):
            return r
    return None


def paired(a, b):
    seeds = sorted(set(a["scores"]) & set(b["scores"]))
    d = [a["scores"][s] - b["scores"][s] for s in seeds]
    m, ci = mean_ci(d)
    return m, ci, len(seeds)


def verdict(m, ci, expect):
    if math.isnan(m) or math.isnan(ci):
        return "inconclusive (too few episodes)"
    if expect == "a<=b":  # the claim: a is not better than b
        return "reproduced" if m - ci <= 0 else "not reproduced"
    if m - ci > 0:
        return "reproduced (difference > 0 at 95%)"
    if m + ci < 0:
        return "contradicted (difference < 0 at 95%)"
    return "inconclusive (interval contains 0)"


def adaptive_claim(rows, c):
    """The claims-table row of an adaptive beta rule (`series`) against the fixed betas of
    `fixed_series` over `groups` (one per drift speed): per group the paired difference to
    that group's best fixed beta (the goal: within `margin`, default 0.01), and the paired
    difference to the best single beta across groups (the one of the best mean over the
    groups; per seed, the mean over the groups of the differences). Selecting the best
    fixed beta on the same episodes favours the fixed betas."""
    groups, margin = c["groups"], c.get("margin", 0.01)
    label = "| %s | %s | " % (c["text"], c["paper"])
    ours = [r for r in rows if r["series"] == c["series"] and r["group"] in groups]
    fixed = [r for r in rows if r["series"] == c["fixed_series"] and r["group"] in groups]
    if len({r["group"] for r in ours}) < len(groups) or not fixed:
        return label + "no results | pending |"
    adaptive = {r["group"]: r for r in ours}
    parts, within, within_95, below_95 = [], True, True, False
    for g in groups:
        cands = [r for r in fixed if r["group"] == g]
        best = max(cands, key=lambda r: mean_ci(list(r["scores"].values()))[0])
        dm, dci, n = paired(adaptive[g], best)
        within &= dm >= -margin
        within_95 &= dm - dci >= -margin
        below_95 |= dm + dci < -margin
        parts.append("%s: %.3f vs G %g %.3f, %+.3f ± %.3f (n=%d)" % (
            g, mean_ci(list(adaptive[g]["scores"].values()))[0], best["beta"],
            mean_ci(list(best["scores"].values()))[0], dm, dci, n))
    betas = sorted({r["beta"] for r in fixed if all(
        any(f["group"] == g and f["beta"] == r["beta"] for f in fixed) for g in groups)})
    def mean_over_groups(beta):
        return sum(mean_ci(list(next(f for f in fixed if f["group"] == g and f["beta"] == beta)
                                ["scores"].values()))[0] for g in groups) / len(groups)
    single = max(betas, key=mean_over_groups)
    seeds = sorted(set.intersection(*[set(adaptive[g]["scores"]) for g in groups] + [
        set(next(f for f in fixed if f["group"] == g and f["beta"] == single)["scores"]) for g in groups]))
    diffs = [sum(adaptive[g]["scores"][s] - next(f for f in fixed if f["group"] == g and f["beta"] == single)
                 ["scores"][s] for g in groups) / len(groups) for s in seeds]
    sm, sci = mean_ci(diffs)
    ours_mean = sum(mean_ci(list(adaptive[g]["scores"].values()))[0] for g in groups) / len(groups)
    parts.append("mean over drifts %.3f vs best single G %g %.3f, %+.3f ± %.3f (n=%d, per-seed mean over drifts)" %
                 (ours_mean, single, mean_over_groups(single), sm, sci, len(seeds)))
    if below_95:
        w = "not met: below the best fixed G by more than %g at 95%% at some drift" % margin
    elif within_95:
        w = "met at 95%% at every drift (interval above -%g)" % margin
    elif within:
        w = "met on the means at every drift (intervals reach below -%g)" % margin
    else:
        w = "not met on the means at some drift (within the intervals)"
    if sm - sci > 0:
        v = "beats the best single G (difference > 0 at 95%)"
    elif sm > 0:
        v = "above the best single G on the means (interval contains 0)"
    elif sm + sci < 0:
        v = "below the best single G at 95%"
    else:
        v = "not above the best single G (interval contains 0)"
    return label + "; ".join(parts) + " | within %g of the best fixed G: %s; %s |" % (margin, w, v)


def load_rows(fig, root):
    """The merged rows of a figure with per-seed scores from its episodes.jsonl."""
    fig_dir = os.path.join(root, fig)
    rows = read_jsonl(os.path.join(fig_dir, "results.jsonl"))
    eps = read_jsonl(os.path.join(fig_dir, "episodes.jsonl"))
    for r in rows:
        mine = [e for e in eps if e.get("group") == r["group"] and e.get("run") == r["run"]]
        r["scores"] = {e["seed"]: e["score"] for e in mine}
        r["successes"] = {e["seed"]: bool(e.get("success")) for e in mine}
    return rows


def headline(root):
    """The paper's headline setting (dynamic PushT, drift 1.5, h = 1) from Fig. 8's runs:
    random against selfgad at each G, paired over the shared seeds."""
    rows = [r for r in load_rows("fig8", root) if r["group"] == "pusht_d1p5"]
    base = next((r for r in rows if r["sampler"] == "random"), None)
    if base is None:
        return []
    out = ["## Headline: dynamic PushT, drift 1.5, h = 1 (Fig. 8's runs)", "",
           "The paper: Self-GAD +26.5% over random at drift 1.5 (Fig. 4). Ours, one sample, 400 steps:", "",
           "| sampler | G | K | score (95% CI) | relative to random | paired difference |", "|---|---|---|---|---|---|"]
    for r in sorted(rows, key=lambda r: (r["sampler"] != "random", r["beta"])):
        m, ci = mean_ci(list(r["scores"].values()))
        if r is base:
            out.append("| random | - | %d | %.3f ± %.3f | - | - |" % (len(r["scores"]), m, ci))
            continue
        dm, dci, n = paired(r, base)
        name, g = r["sampler"], "%g" % r["beta"]
        if r.get("series", "").startswith("adaptive"):  # an adaptive beta rule: beta is its static G
            name, g = "%s (`%s`)" % (r["sampler"], r["series"]), "%g x factor" % r["beta"]
        out.append("| %s | %s | %d | %.3f ± %.3f | %+.1f%% | %+.3f ± %.3f (n=%d) |" %
                   (name, g, len(r["scores"]), m, ci, (m / base["score"] - 1) * 100, dm, dci, n))
    return out + [""]


def report(root):
    lines = ["# The paper's experiments: ours against the paper's stated numbers", "",
             "Generated by `scripts/paper/paper.py report` from `results/paper/<fig>/` (do not edit;",
             "`scripts/paper.sh <fig>` re-runs and rewrites it). Scores are PushT's max coverage",
             "(other tasks: their score), means with 95% Student-t intervals over episodes; success",
             "rates with Wilson intervals; paired differences over the seeds both ran. `selfgad` is",
             "the paper's operator (reference defaults; beta is the reference's G), `selfgad_proximal`",
             "this project's variant. The paper's numbers are relative improvements as stated in its text.",
             ""]
    lines += headline(root)
    for fig in FIGS:
        spec = load_spec(fig)
        rows = load_rows(fig, root)
        lines += ["## %s: %s" % (fig, spec["title"]), "", spec.get("setting", ""), ""]
        if spec.get("needs_note"):
            lines += [spec["needs_note"], ""]
        missing = []
        for g in spec["groups"]:
            for p in (g["checkpoint"], g.get("weak_checkpoint", "")):
                if p and not os.path.isfile(os.path.join(REPO, p)) and p not in missing:
                    missing.append(p)
        if missing:
            lines += ["**Skipped configurations:** no model %s yet (trained elsewhere); their rows "
                      "and claims wait for it." % ", ".join("`%s`" % m for m in missing), ""]
        if not rows:
            lines += ["No results yet (`scripts/paper.sh %s`)." % fig, ""]
        else:
            if os.path.isfile(os.path.join(root, fig, fig + ".png")):
                lines += ["![%s](%s/%s.png)" % (fig, fig, fig), ""]
            held = bool(spec.get("show_held"))
            lines += ["| group | run | K | score (95% CI) | success [95% CI] |" +
                      (" held steps per episode | delay d, mean (max) |" if held else "") +
                      " paired vs the group's baseline |",
                      "|---|---|---|---|---|%s---|" % ("---|---|" if held else "")]
            base_of = {}  # per (group, horizon): its random row, else its first row
            for r in rows:
                key = (r["group"], r["horizon"])
                if key not in base_of or (r["sampler"] == "random" and base_of[key]["sampler"] != "random"):
                    base_of[key] = r
            for r in rows:
                m, ci = mean_ci(list(r["scores"].values()))
                k = len(r["successes"])
                p, lo, hi = wilson(sum(r["successes"].values()), k)
                base = base_of[(r["group"], r["horizon"])]
                if base is r:
                    pd = "(baseline)"
                else:
                    dm, dci, n = paired(r, base)
                    pd = "%+.3f ± %.3f (n=%d)" % (dm, dci, n)
                # Rows written before sgad-rollout reported the delay have no delay fields.
                delay = ("%.2f (max %d)" % (r["delay_steps_mean"], r.get("delay_steps_max", 0))
                         if "delay_steps_mean" in r else "-")
                extra = " %.1f | %s |" % (r.get("held_steps", 0) / max(k, 1), delay) if held else ""
                lines.append("| %s | `%s` | %d | %.3f ± %.3f | %.2f [%.2f, %.2f] |%s %s |" %
                             (r["group"], r["run"], k, m, ci, p, lo, hi, extra, pd))
            lines.append("")
        lines += ["| claim | paper | ours (relative; paired difference) | verdict |", "|---|---|---|---|"]
        for c in spec.get("claims", []):
            if c.get("kind") == "adaptive":
                lines.append(adaptive_claim(rows, c))
                continue
            a, b = find_row(rows, c["a"]), find_row(rows, c["b"]) if "b" in c else None
            if a is None or ("b" in c and b is None):
                lines.append("| %s | %s | no results | pending |" % (c["text"], c["paper"]))
                continue
            if b is None:
                lines.append("| %s | %s | %.3f | %s |" % (c["text"], c["paper"], a["score"], "see table"))
                continue
            dm, dci, n = paired(a, b)
            rel = (a["score"] / b["score"] - 1) * 100 if b["score"] else float("nan")
            lines.append("| %s | %s | %+.1f%% (%+.3f ± %.3f, n=%d) | %s |" %
                         (c["text"], c["paper"], rel, dm, dci, n, verdict(dm, dci, c.get("expect", "a>b"))))
        best_path = os.path.join(root, fig, "best_beta.json")
        if spec.get("best_beta_series") and os.path.isfile(best_path):
            with open(best_path) as f:
                bb = json.load(f)
            lines += ["", "Best G per drift speed (`%s/best_beta.json`, read by Figs. 2-5): %s." %
                      (fig, ", ".join("drift %s: G = %g (score %.3f, K = %d)" %
                                      (k, v, bb["score"][k], bb["episodes"][k]) for k, v in bb["best_beta"].items()))]
        lines += ["", spec.get("notes", ""), ""]
    with open(os.path.join(root, "REPORT.md"), "w") as f:
        f.write("\n".join(lines).rstrip() + "\n")


def compare(fig, check, root):
    key = lambda e: (e.get("group"), e["run"], e.get("config"), e["seed"])
    ref = {key(e): e for e in read_jsonl(os.path.join(root, fig, "episodes.jsonl"))}
    got = read_jsonl(os.path.join(check, fig, "episodes.jsonl"))
    spec = load_spec(fig)
    wall = [g["name"] for g in spec["groups"] if g.get("clock", "lockstep") != "lockstep"]
    same = differ = absent = unclocked = 0
    for e in got:
        if any(e.get("group") == w or str(e.get("group", "")).startswith(w + "_d") for w in wall):
            unclocked += 1  # a realtime clock's episodes depend on the machine's timing
            continue
        r = ref.get(key(e))
        if r is None:
            absent += 1
            continue
        fields = ("steps", "score", "success", "held_steps", "late_chunks")
        if all(r.get(f) == e.get(f) for f in fields):
            same += 1
        else:
            differ += 1
            print("DIFFERS %s seed %s: committed %s, now %s" % (e["run"], e["seed"], r["score"], e["score"]))
    print("%s: %d episodes bit-identical to the committed ones, %d differ, %d not committed" %
          (fig, same, differ, absent))
    if unclocked:
        print("%s: %d episodes of realtime-clock groups not compared (they depend on the machine's timing)" %
              (fig, unclocked))
    if absent:
        print("%s: an episode counts as committed only with the same configuration hash; if the committed "
              "runs carry other hashes, `scripts/paper/rehash.py check %s` says so and `rehash.py compare` "
              "checks them on (group, run, seed)" % (fig, fig))
    return 1 if differ else 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("command", choices=["plan", "collect", "report", "compare"])
    ap.add_argument("fig", nargs="?")
    ap.add_argument("--episodes", type=int, default=0)
    ap.add_argument("--root", default=os.path.join(REPO, "results", "paper"))
    ap.add_argument("--check")
    ap.add_argument("--config-dir", help="plan: write the configs here instead of ROOT/FIG/configs")
    a = ap.parse_args()
    if a.command != "report" and a.fig not in FIGS:
        ap.error("figure must be one of " + ", ".join(FIGS))
    if a.command == "plan":
        plan(a.fig, a.episodes, a.root, a.config_dir)
    elif a.command == "collect":
        collect(a.fig, a.root)
    elif a.command == "report":
        report(a.root)
    else:
        sys.exit(compare(a.fig, a.check, a.root))


if __name__ == "__main__":
    main()
