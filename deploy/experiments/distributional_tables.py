"""The tables of docs/results.md's "Where a distributional critic should matter", from the files
deploy/experiments/distributional.sh writes. Prints Markdown.

usage: distributional_tables.py OUT "SEEDS" "AGENTS" "TASKS" SMALL_KAPPA [STEPS ONLINE]

Every cell is the mean ± the sample standard deviation (n - 1 in the denominator) over seeds,
followed by the per-seed values in the order of SEEDS ("–" where a seed's run is missing).
"""
import json
import os
import statistics
import sys

import numpy as np

out, seeds, agents, tasks, small_kappa = sys.argv[1], sys.argv[2].split(), sys.argv[3].split(), \
    sys.argv[4].split(), sys.argv[5]
steps = int(sys.argv[6]) if len(sys.argv) > 6 else 3000
online = int(sys.argv[7]) if len(sys.argv) > 7 else 2000

RISKY = "pointmaze-risky-v0"
# The risky maze's shortcut cells (1, 3)-(1, 5) (common/tasks/maze_maps.cc; cell (i, j) is centred
# at (4 j - 4, 4 i - 4), 4 units wide): an episode took the shortcut when any of its positions
# lies in them.
SHORTCUT_X, SHORTCUT_Y = (6.0, 18.0), (-2.0, 2.0)


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def cell(values, digits=1):
    """values: one per seed in SEEDS order, None for a missing run."""
    have = [v for v in values if v is not None]
    if not have:
        return "–"
    sd = statistics.stdev(have) if len(have) > 1 else 0.0  # sample std, n - 1
    per_seed = ", ".join("–" if v is None else f"{v:.{digits}f}" for v in values)
    return f"{statistics.mean(have):.{digits}f} ± {sd:.{digits}f} [{per_seed}]"


def finals(kind, env, agent):
    """One final evaluation per seed in SEEDS order (None where missing)."""
    rows = [load(os.path.join(out, kind, env, f"{agent}-s{s}", "final.json")) for s in seeds]
    return [r if r and "success" in r else None for r in rows]


def col(rows, key):
    return [None if r is None else r[key] for r in rows]


def shortcut_share(npz_path):
    """% of the episodes in an OGBench-layout file (observations, terminals) that enter the
    risky maze's shortcut cells, or None when the file is missing."""
    if not os.path.exists(npz_path):
        return None
    d = np.load(npz_path)
    xy, ends = d["observations"][:, :2], np.flatnonzero(d["terminals"] > 0)
    inside = ((xy[:, 0] >= SHORTCUT_X[0]) & (xy[:, 0] <= SHORTCUT_X[1]) &
              (xy[:, 1] >= SHORTCUT_Y[0]) & (xy[:, 1] <= SHORTCUT_Y[1]))
    starts = np.concatenate([[0], ends[:-1] + 1])
    took = [bool(inside[a:b + 1].any()) for a, b in zip(starts, ends)]
    return 100.0 * sum(took) / len(took) if took else None


for key, title in (("success", "final success (%, 50 episodes)"),
                   ("return_mean", "final mean return (undiscounted)")):
    print(f"**Offline, {title}**, mean ± sample std (n − 1) over seeds [per seed]:\n")
    print("| task | " + " | ".join(a.upper() for a in agents) + " |")
    print("|---|" + "---:|" * len(agents))
    for env in tasks:
        print(f"| {env} | " + " | ".join(cell(col(finals("offline", env, a), key))
                                          for a in agents) + " |")
    print()

stitch = "pointmaze-tworoute-v0"
print(f"**Stitching with faster targets** ({stitch}, stitch data, τ 0.05 instead of 0.005), "
      "final success (%) and mean return, mean ± sample std (n − 1) over seeds [per seed]:\n")
print("| agent | success | return |")
print("|---|---:|---:|")
for a in agents:
    rs = finals("offline", stitch, f"tau0.05-{a}")
    print(f"| {a.upper()} | {cell(col(rs, 'success'))} | {cell(col(rs, 'return_mean'))} |")
print()

print(f"**Offline to online**, final success (%) and mean return, 50 episodes, mean ± sample std "
      f"(n − 1) over seeds [per seed]; *before* is the offline run's final checkpoint ({steps:,} steps), which "
      f"the online run starts from; *after* is {steps:,} offline + {online:,} online steps; the "
      f"*control* trains offline only for the same {steps + online:,} steps:\n")
for key, what in (("success", "success"), ("return_mean", "return")):
    print(f"| task | agent | {what} before | {what} after | {what} control |")
    print("|---|---|---:|---:|---:|")
    for env in tasks:
        for a in agents:
            print(f"| {env} | {a.upper()} | {cell(col(finals('offline', env, a), key))} | "
                  f"{cell(col(finals('o2o', env, a), key))} | "
                  f"{cell(col(finals('control', env, a), key))} |")
    print()

if RISKY in tasks:
    data = shortcut_share(os.path.join(out, "data", "risky.npz"))
    print(f"**Risky maze: % of the 50 evaluation episodes that enter the shortcut** (from "
          f"`dfc eval --trajectories`), mean ± sample std (n − 1) over seeds [per seed]; the data: "
          f"{'–' if data is None else f'{data:.1f}'} % of its episodes:\n")
    print("| agent | offline | after online | control |")
    print("|---|---:|---:|---:|")
    for a in agents:
        cells = [cell([shortcut_share(os.path.join(out, kind, RISKY, f"{a}-s{s}",
                                                   "final-trajectories.npz")) for s in seeds])
                 for kind in ("offline", "o2o", "control")]
        print(f"| {a.upper()} | " + " | ".join(cells) + " |")
    print()

print("**DFC at the risky fork** (γ 0.95, τ 0.05; start cell, first action given, then DFC's "
      "policy), mean ± sample std (n − 1) over seeds [per seed] of each seed's numbers; "
      "returns discounted:\n")
print("| run | first action | truth mean | truth std | main mean | main std | flow mean | "
      "flow std | W1 main→truth | W1 flow→truth | W1 main→Huber quantiles | "
      "W1 Huber quantiles→truth |")
print("|---|---|" + "---:|" * 10)
variants = [(f"fork-dfc-kappa{k}", f"κ {k}, 3,000 steps", seeds) for k in ("1", small_kappa)]
variants.append(("fork-long-dfc-kappa1", "κ 1, 12,000 steps", ["0"]))
for label, name, vseeds in variants:
    for action in ("shortcut", "detour"):
        js = [load(os.path.join(out, "fork", f"{label}-s{s}-{action}.json")) for s in vseeds]
        js = [j for j in js if j]
        if not js:
            continue
        cols = [[j["truth"]["mean"] for j in js], [j["truth"]["std"] for j in js],
                [j["main"]["mean"] for j in js], [j["main"]["std"] for j in js],
                [j["flow"]["mean"] for j in js], [j["flow"]["std"] for j in js],
                [j["w1"]["main_to_truth"] for j in js], [j["w1"]["flow_to_truth"] for j in js],
                [j["w1"]["main_to_huber_quantiles"] for j in js],
                [j["w1"]["huber_quantiles_to_truth"] for j in js]]
        print(f"| {name} | {action} | " + " | ".join(cell(c, 2) for c in cols) + " |")
print()
print("Policy of the fork runs (final, 50 episodes):\n")
print("| run | success | return (undiscounted) |")
print("|---|---:|---:|")
for label, name, vseeds in variants:
    rs = [load(os.path.join(out, "offline", "pointmaze-risky-v0", f"{label}-s{s}", "final.json"))
          for s in vseeds]
    rs = [r for r in rs if r and "success" in r]
    print(f"| {name} | {cell([r['success'] for r in rs])} | "
          f"{cell([r['return_mean'] for r in rs])} |")
print()

print("**The one-step bimodal return** (r = ±1, p = 1/2; one seed):\n")
print("| κ | main std | flow std | W1 main→truth | W1 flow→truth | W1 main→Huber quantiles | "
      "W1 Huber quantiles→truth |")
print("|---|---:|---:|---:|---:|---:|---:|")
for kappa in ("1", small_kappa):
    j = load(os.path.join(out, "bandit", f"dfc-kappa{kappa}.json"))
    if not j:
        continue
    w = j["w1"]
    print(f"| {kappa} | {j['main']['std']:.3f} | {j['flow']['std']:.3f} | "
          f"{w['main_to_truth']:.3f} | {w['flow_to_truth']:.3f} | "
          f"{w['main_to_huber_quantiles']:.3f} | {w['huber_quantiles_to_truth']:.3f} |")
