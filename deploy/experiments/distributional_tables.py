"""The tables of docs/results.md's "Where a distributional critic should matter", from the files
deploy/experiments/distributional.sh writes. Prints Markdown.

usage: distributional_tables.py OUT "SEEDS" "AGENTS" "TASKS" SMALL_KAPPA
"""
import json
import os
import statistics
import sys

out, seeds, agents, tasks, small_kappa = sys.argv[1], sys.argv[2].split(), sys.argv[3].split(), \
    sys.argv[4].split(), sys.argv[5]


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def cell(values, digits=1):
    if not values:
        return "–"
    sd = statistics.pstdev(values) if len(values) > 1 else 0.0
    return f"{statistics.mean(values):.{digits}f} ± {sd:.{digits}f} (n={len(values)})"


def finals(kind, env, agent):
    rows = [load(os.path.join(out, kind, env, f"{agent}-s{s}", "final.json")) for s in seeds]
    return [r for r in rows if r and "success" in r]


for key, title in (("success", "final success (%, 50 episodes)"),
                   ("return_mean", "final mean return (undiscounted)")):
    print(f"**Offline, {title}**, mean ± std over seeds:\n")
    print("| task | " + " | ".join(a.upper() for a in agents) + " |")
    print("|---|" + "---:|" * len(agents))
    for env in tasks:
        print(f"| {env} | " + " | ".join(cell([r[key] for r in finals("offline", env, a)])
                                          for a in agents) + " |")
    print()

stitch = "pointmaze-tworoute-v0"
print(f"**Stitching with faster targets** ({stitch}, stitch data, τ 0.05 instead of 0.005), "
      "final success (%) and mean return, mean ± std over seeds:\n")
print("| agent | success | return |")
print("|---|---:|---:|")
for a in agents:
    rs = finals("offline", stitch, f"tau0.05-{a}")
    print(f"| {a.upper()} | {cell([r['success'] for r in rs])} | "
          f"{cell([r['return_mean'] for r in rs])} |")
print()

print("**Offline to online**, final success (%) and mean return, 50 episodes, mean ± std over "
      "seeds; *before* is the offline run's final checkpoint, which the online run starts from:\n")
print("| task | agent | success before | success after | return before | return after |")
print("|---|---|---:|---:|---:|---:|")
for env in tasks:
    for a in agents:
        before, after = finals("offline", env, a), finals("o2o", env, a)
        print(f"| {env} | {a.upper()} | {cell([r['success'] for r in before])} | "
              f"{cell([r['success'] for r in after])} | "
              f"{cell([r['return_mean'] for r in before])} | "
              f"{cell([r['return_mean'] for r in after])} |")
print()

print("**DFC at the risky fork** (γ 0.95, τ 0.05; start cell, first action given, then DFC's "
      "policy), mean ± std over seeds of each seed's numbers; returns discounted:\n")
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
