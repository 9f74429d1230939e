#!/usr/bin/env bash
# Reproduces docs/results.md, "Part 3 — the ant": FQL and DFC on antmaze-medium navigate data that
# dfc collects with its shipped walker, offline then online, through `dfc launch` (replay +
# learner + 2 actors over DDS), for several seeds, at CPU scale (cpu-small). Each run's offline
# result is its evaluation at the end of the offline phase; its online result, at the end of the
# run. Run from the repository root after building:
#
#   deploy/experiments/antmaze.sh [OUT]          (default runs/antmaze)
#
# Environment knobs: SEEDS (default "0 1 2"), OFFLINE / ONLINE (steps, default 5000 / 5000),
# EPISODES (dataset episodes, default 1000: OGBench's 1000 x 1001), AGENTS (default "fql dfc"),
# EVAL_EPISODES (default 20). The task preset is antmaze-large-navigate's (alpha 10, discount
# 0.99, q_agg min: FQL's values for every OGBench antmaze; the paper lists no medium row).
set -euo pipefail

DFC=${DFC:-build/deploy/dfc}
OUT=${1:-runs/antmaze}
SEEDS=${SEEDS:-"0 1 2"}
OFFLINE=${OFFLINE:-5000}
ONLINE=${ONLINE:-5000}
EPISODES=${EPISODES:-1000}
AGENTS=${AGENTS:-"fql dfc"}
EVAL_EPISODES=${EVAL_EPISODES:-20}
ENV=antmaze-medium-navigate-singletask-task1-v0
DATA="$OUT/data/antmaze-medium-navigate-v0.npz"
export OMP_WAIT_POLICY=passive

mkdir -p "$OUT/data" "$OUT/o2o"
[[ -f "$DATA" ]] ||
  "$DFC" dataset generate --env antmaze-medium-navigate-v0 --episodes "$EPISODES" --seed 0 \
    --out "$DATA"

domain=120
for agent in $AGENTS; do
  for seed in $SEEDS; do
    run="$OUT/o2o/$agent-s$seed"
    domain=$((domain + 1))
    if [[ -f "$run/eval.csv" ]] && grep -q ",1$" "$run/eval.csv"; then continue; fi
    rm -rf "$run"
    "$DFC" launch --env "$ENV" --dataset "$DATA" --agent "$agent" \
      --preset ogbench/antmaze-large-navigate --preset cpu-small --set seed="$seed" \
      --set eval_every="$OFFLINE" --set eval_episodes="$EVAL_EPISODES" --actors 2 \
      --offline-steps "$OFFLINE" --online-steps "$ONLINE" --domain "$domain" --out "$run" \
      > "$run.log" 2>&1 || echo "failed: $run (see $run.log)"
    echo "done: $run"
  done
done

# The table: success and return at the end of each phase, mean +- std over seeds.
python3 - "$OUT" "$SEEDS" "$AGENTS" "$OFFLINE" <<'PY'
import csv, os, statistics, sys
out, seeds, agents, offline = sys.argv[1], sys.argv[2].split(), sys.argv[3].split(), int(sys.argv[4])
def cell(vals, digits=1):
    if not vals:
        return "–"
    sd = statistics.stdev(vals) if len(vals) > 1 else 0.0  # sample std, n - 1
    return f"{statistics.mean(vals):.{digits}f} ± {sd:.{digits}f} (n={len(vals)})"
print("| agent | offline success % | offline return | online success % | online return |")
print("|---|---:|---:|---:|---:|")
for a in agents:
    off_s, off_r, on_s, on_r = [], [], [], []
    for s in seeds:
        p = os.path.join(out, "o2o", f"{a}-s{s}", "eval.csv")
        if not os.path.exists(p):
            continue
        rows = list(csv.DictReader(open(p)))
        off = [r for r in rows if int(float(r["step"])) == offline]
        on = [r for r in rows if float(r.get("online", 0)) >= 0.5]
        if off:
            off_s.append(float(off[-1]["success"])); off_r.append(float(off[-1]["return_mean"]))
        if on:
            on_s.append(float(on[-1]["success"])); on_r.append(float(on[-1]["return_mean"]))
    print(f"| {a.upper()} | {cell(off_s)} | {cell(off_r)} | {cell(on_s)} | {cell(on_r)} |")
PY
