#!/usr/bin/env python3
"""The tables of deploy/experiments/bf16.sh: fp32 against bf16_inference, per metric.

Usage: bf16_tables.py OUT SEEDS PRECISIONS ANT_OFFLINE

For each metric: mean +- sample std (n - 1) over seeds for each precision, then the paired
difference (bf16 - fp32, seed by seed: the runs share seed, data and config) as mean +- sample
std, and whether the mean difference sits inside the seed spread (|mean diff| <= the larger of the
two precisions' sample std)."""
import csv
import json
import os
import statistics
import sys

out, seeds, precisions, ant_offline = sys.argv[1], sys.argv[2].split(), sys.argv[3].split(), int(
    sys.argv[4])


def load_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def sd(vals):
    return statistics.stdev(vals) if len(vals) > 1 else 0.0


def cell(vals, digits):
    if not vals:
        return "–"
    return f"{statistics.mean(vals):.{digits}f} ± {sd(vals):.{digits}f} (n={len(vals)})"


def row(name, per_seed, digits=1):
    """per_seed: {precision: {seed: value}}."""
    cells = [cell(list(per_seed[p].values()), digits) for p in precisions]
    diff, verdict = "–", "–"
    if len(precisions) == 2:
        a, b = per_seed[precisions[0]], per_seed[precisions[1]]
        common = [s for s in seeds if s in a and s in b]
        if common:
            d = [b[s] - a[s] for s in common]
            diff = f"{statistics.mean(d):+.{digits}f} ± {sd(d):.{digits}f}"
            spread = max(sd(list(a.values())), sd(list(b.values())))
            verdict = "inside" if abs(statistics.mean(d)) <= spread else "OUTSIDE"
    print(f"| {name} | " + " | ".join(cells) + f" | {diff} | {verdict} |")


def header(title):
    print(f"\n**{title}**\n")
    print("| metric | " + " | ".join(precisions) + " | Δ (bf16 − fp32, paired) | in seed spread |")
    print("|---|" + "---:|" * (len(precisions) + 1) + "---|")


def final_metrics(kind):
    res = {m: {p: {} for p in precisions} for m in ("success", "return_mean")}
    for p in precisions:
        for s in seeds:
            j = load_json(os.path.join(out, kind, f"dfc-{p}-s{s}", "final.json"))
            if j:
                for m in res:
                    res[m][p][s] = float(j[m])
    return res


for kind, title in (("risky", "pointmaze-risky-v0, offline (final, 50 episodes)"),
                    ("o2o", "pointmaze-risky-v0, offline to online (final, 50 episodes)")):
    res = final_metrics(kind)
    header(title)
    row("success %", res["success"])
    row("mean return", res["return_mean"])

w1 = {}
for action in ("shortcut", "detour"):
    for key in ("main_to_truth", "flow_to_truth"):
        w1[(action, key)] = {p: {} for p in precisions}
        for p in precisions:
            for s in seeds:
                j = load_json(os.path.join(out, "fork", f"dfc-{p}-s{s}-{action}.json"))
                if j:
                    w1[(action, key)][p][s] = float(j["w1"][key])
header("pointmaze-risky-v0, the risky fork (γ 0.95, τ 0.05, 3,000 steps): W1 to Monte Carlo truth (discounted returns)")
for (action, key), vals in w1.items():
    row(f"{action}: W1 {key.replace('_to_', '→').replace('main', 'main critic').replace('flow', 'flow critic')}",
        vals, 3)

ant = {m: {p: {} for p in precisions} for m in ("off_s", "off_r", "on_s", "on_r")}
for p in precisions:
    for s in seeds:
        path = os.path.join(out, "ant", f"dfc-{p}-s{s}", "eval.csv")
        if not os.path.exists(path):
            continue
        rows = list(csv.DictReader(open(path)))
        off = [r for r in rows if int(float(r["step"])) == ant_offline]
        on = [r for r in rows if float(r.get("online", 0)) >= 0.5]
        if off:
            ant["off_s"][p][s] = float(off[-1]["success"])
            ant["off_r"][p][s] = float(off[-1]["return_mean"])
        if on:
            ant["on_s"][p][s] = float(on[-1]["success"])
            ant["on_r"][p][s] = float(on[-1]["return_mean"])
header("antmaze-medium-navigate-singletask-task1-v0 (20 episodes at the switch and at the end)")
row("offline success %", ant["off_s"])
row("offline mean return", ant["off_r"])
row("online success %", ant["on_s"])
row("online mean return", ant["on_r"])

# The learner's own view: its losses and values at the end of each run (the mean of the last 4
# logged rows of metrics.csv), where success alone cannot tell the precisions apart.
DIAG = ("flow_critic_loss", "main_critic_loss", "bellman_mean", "q_pi_mean", "distill_loss")
for kind, title in (("risky", "pointmaze-risky-v0 offline"), ("o2o", "pointmaze-risky-v0 online"),
                    ("ant", "antmaze-medium task 1, offline + online")):
    res = {m: {p: {} for p in precisions} for m in DIAG}
    for p in precisions:
        for s in seeds:
            path = os.path.join(out, kind, f"dfc-{p}-s{s}", "metrics.csv")
            if not os.path.exists(path):
                continue
            rows = [r for r in csv.DictReader(open(path)) if r.get("flow_critic_loss")]
            for m in DIAG:
                vals = [float(r[m]) for r in rows[-4:] if r.get(m)]
                if vals:
                    res[m][p][s] = statistics.mean(vals)
    header(f"{title}: the learner's metrics at the end (mean of the last 4 logged rows)")
    for m in DIAG:
        row(m, res[m], 3)

# Which kernel set and precision each run really used (config.txt's matmul line).
print()
for kind in ("risky", "ant"):
    for p in precisions:
        path = os.path.join(out, kind, f"dfc-{p}-s{seeds[0]}", "config.txt")
        try:
            line = next((l.strip() for l in open(path) if "precision" in l.lower()), "(not recorded)")
        except OSError:
            continue
        print(f"- {kind} {p}: {line}")
