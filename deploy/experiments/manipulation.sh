#!/usr/bin/env bash
# Reproduces docs/results.md, "Part 4 — manipulation": FQL and DFC on OGBench's manipulation
# tasks with play data that dfc generates with its own play oracle, for several seeds, at CPU
# scale (cpu-small). For each task, agent and seed it runs
#   - offline to online: one `dfc launch` (replay + learner + 2 actors stepping the arm over DDS),
#     OFFLINE steps on the data, then ONLINE steps; its offline result is the evaluation at the
#     switch, its online result the one at the end;
#   - the same-steps offline control: one `dfc train` of OFFLINE + ONLINE steps on the same data,
#     so that "online helped" is not "more steps helped".
# Run from the repository root after building:
#
#   deploy/experiments/manipulation.sh [OUT]          (default runs/manipulation)
#
# Environment knobs: TASKS (singletask names, default the three of docs/results.md), SEEDS
# (default "0 1 2"), OFFLINE / ONLINE (steps, default 5000 / 5000), EPISODES (dataset episodes,
# default 1000: OGBench's 1000 x 1001), AGENTS (default "fql dfc"), EVAL_EPISODES (default 20),
# CONTROL (1: also run the offline control, default 1). Each task gets its family's preset
# (ogbench/cube-single-play, ...: the paper's alpha).
set -euo pipefail

DFC=${DFC:-build/deploy/dfc}
OUT=${1:-runs/manipulation}
TASKS=${TASKS:-"cube-single-play-singletask-task2-v0 cube-double-play-singletask-task1-v0 puzzle-3x3-play-singletask-task1-v0"}
SEEDS=${SEEDS:-"0 1 2"}
OFFLINE=${OFFLINE:-5000}
ONLINE=${ONLINE:-5000}
EPISODES=${EPISODES:-1000}
AGENTS=${AGENTS:-"fql dfc"}
EVAL_EPISODES=${EVAL_EPISODES:-20}
CONTROL=${CONTROL:-1}
export OMP_WAIT_POLICY=passive

mkdir -p "$OUT/data" "$OUT/o2o" "$OUT/offline"
domain=140
for task in $TASKS; do
  scene=${task%%-play-*}  # cube-single, cube-double, puzzle-3x3, scene
  data="$OUT/data/$scene-play-v0.npz"
  [[ -f "$data" ]] ||
    "$DFC" dataset generate --env "$scene-play-v0" --episodes "$EPISODES" --seed 0 --out "$data"
  for agent in $AGENTS; do
    for seed in $SEEDS; do
      run="$OUT/o2o/$task-$agent-s$seed"
      domain=$((domain + 1))
      if ! { [[ -f "$run/eval.csv" ]] && grep -q ",1$" "$run/eval.csv"; }; then
        rm -rf "$run"
        "$DFC" launch --env "$task" --dataset "$data" --agent "$agent" \
          --preset "ogbench/$scene-play" --preset cpu-small --set seed="$seed" \
          --set eval_every="$OFFLINE" --set eval_episodes="$EVAL_EPISODES" --actors 2 \
          --offline-steps "$OFFLINE" --online-steps "$ONLINE" --domain "$domain" --out "$run" \
          > "$run.log" 2>&1 || echo "failed: $run (see $run.log)"
        echo "done: $run"
      fi
      [[ "$CONTROL" == 1 ]] || continue
      ctl="$OUT/offline/$task-$agent-s$seed"
      [[ -f "$ctl/eval.csv" ]] && continue
      rm -rf "$ctl"
      "$DFC" train --env "$task" --dataset "$data" --agent "$agent" \
        --preset "ogbench/$scene-play" --preset cpu-small --set seed="$seed" \
        --set eval_every="$((OFFLINE + ONLINE))" --set eval_episodes="$EVAL_EPISODES" \
        --steps "$((OFFLINE + ONLINE))" --out "$ctl" > "$ctl.log" 2>&1 ||
        echo "failed: $ctl (see $ctl.log)"
      echo "done: $ctl"
    done
  done
done

# The table: success and return at the end of each phase, mean +- sample std over seeds.
python3 - "$OUT" "$TASKS" "$SEEDS" "$AGENTS" "$OFFLINE" "$ONLINE" <<'PY'
import csv, os, statistics, sys
out, tasks, seeds, agents = sys.argv[1], sys.argv[2].split(), sys.argv[3].split(), sys.argv[4].split()
offline, online = int(sys.argv[5]), int(sys.argv[6])
def cell(vals, digits=1):
    if not vals:
        return "–"
    sd = statistics.stdev(vals) if len(vals) > 1 else 0.0  # sample std, n - 1
    return f"{statistics.mean(vals):.{digits}f} ± {sd:.{digits}f} (n={len(vals)})"
def rows(path):
    return list(csv.DictReader(open(path))) if os.path.exists(path) else []
print(f"| task | agent | offline {offline // 1000}K success % | online +{online // 1000}K success % "
      f"| offline {(offline + online) // 1000}K (control) success % | online return |")
print("|---|---|---:|---:|---:|---:|")
for t in tasks:
    for a in agents:
        off, on, on_r, ctl = [], [], [], []
        for s in seeds:
            r = rows(os.path.join(out, "o2o", f"{t}-{a}-s{s}", "eval.csv"))
            o = [x for x in r if int(float(x["step"])) == offline]
            n = [x for x in r if float(x.get("online", 0)) >= 0.5]
            if o: off.append(float(o[-1]["success"]))
            if n: on.append(float(n[-1]["success"])); on_r.append(float(n[-1]["return_mean"]))
            c = rows(os.path.join(out, "offline", f"{t}-{a}-s{s}", "eval.csv"))
            if c: ctl.append(float(c[-1]["success"]))
        print(f"| {t} | {a.upper()} | {cell(off)} | {cell(on)} | {cell(ctl)} | {cell(on_r)} |")
PY
