#!/usr/bin/env bash
# Reproduces docs/results.md: FQL, DFC and the paper's ablations FC and DC on dfc's built-in tasks,
# offline (several seeds) and offline-to-online (dfc launch), at CPU scale (cpu-small preset).
# Every number in docs/results.md comes from the files this writes under $OUT; the table at the
# end is printed as Markdown. Run from the repository root after building:
#
#   deploy/experiments/results.sh [OUT]          (default runs/results)
#
# Environment knobs: SEEDS (default "0 1 2"), STEPS (offline steps, default 3000), O2O_OFFLINE /
# O2O_ONLINE (default 3000 / 3000), JOBS (parallel offline runs, default 2), AGENTS.
set -euo pipefail

DFC=${DFC:-build/deploy/dfc}
OUT=${1:-runs/results}
SEEDS=${SEEDS:-"0 1 2"}
STEPS=${STEPS:-3000}
AGENTS=${AGENTS:-"fql dfc fc dc"}
JOBS=${JOBS:-2}
O2O_OFFLINE=${O2O_OFFLINE:-3000}
O2O_ONLINE=${O2O_ONLINE:-3000}
export OMP_WAIT_POLICY=passive

mkdir -p "$OUT/data"
MEDIUM=pointmaze-medium-navigate-singletask-task1-v0
TWO=pointmaze-tworoute-v0
[[ -f "$OUT/data/medium-demos.npz" ]] ||
  "$DFC" dataset generate --env "$MEDIUM" --kind task --episodes 100 --episode-steps 501 \
    --seed 0 --out "$OUT/data/medium-demos.npz"
[[ -f "$OUT/data/tworoute.npz" ]] ||
  "$DFC" dataset generate --env "$TWO" --seed 0 --out "$OUT/data/tworoute.npz"

offline_run() {  # env data agent seed
  local env=$1 data=$2 agent=$3 seed=$4
  local run="$OUT/offline/$env/$agent-s$seed"
  if [[ -f "$run/final.json" ]]; then return; fi
  rm -rf "$run"
  OMP_NUM_THREADS=1 "$DFC" train --agent "$agent" --dataset "$data" --env "$env" \
    --preset ogbench/pointmaze-medium-navigate --preset cpu-small --steps "$STEPS" \
    --set seed="$seed" --set eval_every=1000 --set eval_episodes=20 --set log_every=250 \
    --out "$run" > /dev/null 2>"$run.log" || { echo "failed: $run (see $run.log)"; return; }
  OMP_NUM_THREADS=1 "$DFC" eval --checkpoint "$run" --episodes 50 --seed 1000 --json \
    > "$run/final.json" 2>/dev/null
  echo "done: $run $(cat "$run/final.json" | sed 's/.*"success":\([0-9.]*\).*/success \1/')"
}
export -f offline_run
export DFC OUT STEPS

jobs=()
for env_data in "$MEDIUM:$OUT/data/medium-demos.npz" "$TWO:$OUT/data/tworoute.npz"; do
  for agent in $AGENTS; do
    for seed in $SEEDS; do
      jobs+=("${env_data%%:*} ${env_data#*:} $agent $seed")
    done
  done
done
mkdir -p "$OUT/offline/$MEDIUM" "$OUT/offline/$TWO"
printf '%s\n' "${jobs[@]}" | xargs -P "$JOBS" -L 1 bash -c 'offline_run $0 $1 $2 $3'

# Offline-to-online with dfc launch (replay + learner + 2 actors over DDS), one seed per agent.
for agent in fql dfc; do
  run="$OUT/o2o/$TWO/$agent"
  if [[ ! -f "$run/eval.csv" ]]; then
    rm -rf "$run"
    mkdir -p "$(dirname "$run")"
    "$DFC" launch --env "$TWO" --agent "$agent" --preset cpu-small --dataset "$OUT/data/tworoute.npz" \
      --set eval_every=1000 --set eval_episodes=20 --actors 2 \
      --offline-steps "$O2O_OFFLINE" --online-steps "$O2O_ONLINE" --out "$run" --domain 91 \
      > "$run.log" 2>&1 || echo "failed: $run (see $run.log)"
  fi
done

# The tables.
python3 - "$OUT" "$SEEDS" "$AGENTS" "$MEDIUM" "$TWO" <<'PY'
import json, os, statistics, sys, csv
out, seeds, agents, medium, two = sys.argv[1], sys.argv[2].split(), sys.argv[3].split(), sys.argv[4], sys.argv[5]
for key, title, digits in (("success", "final success (%, 50 episodes)", 1),
                           ("return_mean", "final mean return (undiscounted)", 1)):
    print(f"**Offline, {title}**, mean ± std over seeds:\n")
    print("| task | " + " | ".join(a.upper() for a in agents) + " |")
    print("|---|" + "---:|" * len(agents))
    for env in (medium, two):
        cells = []
        for a in agents:
            vals = []
            for s in seeds:
                p = os.path.join(out, "offline", env, f"{a}-s{s}", "final.json")
                if os.path.exists(p):
                    vals.append(json.load(open(p))[key])
            if vals:
                sd = statistics.stdev(vals) if len(vals) > 1 else 0.0  # sample std, n - 1
                cells.append(f"{statistics.mean(vals):.{digits}f} ± {sd:.{digits}f} (n={len(vals)})")
            else:
                cells.append("–")
        print(f"| {env} | " + " | ".join(cells) + " |")
    print()
print("**Offline-to-online** on " + two + " (dfc launch, 2 actors), success % and mean return:\n")
print("| agent | before online | after online |")
print("|---|---:|---:|")
for a in ("fql", "dfc"):
    p = os.path.join(out, "o2o", two, a, "eval.csv")
    if not os.path.exists(p):
        print(f"| {a.upper()} | – | – |"); continue
    rows = list(csv.DictReader(open(p)))
    off = [r for r in rows if float(r.get("online", 0)) < 0.5]
    on = [r for r in rows if float(r.get("online", 0)) >= 0.5]
    b = (f"{float(off[-1]['success']):.1f} %, return {float(off[-1]['return_mean']):.1f} "
         f"(step {off[-1]['step']})") if off else "–"
    e = (f"{float(on[-1]['success']):.1f} %, return {float(on[-1]['return_mean']):.1f} "
         f"(step {on[-1]['step']})") if on else "–"
    print(f"| {a.upper()} | {b} | {e} |")
PY
