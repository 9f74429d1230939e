#!/usr/bin/env bash
# The built-in default job, single process: generate the default dataset if it is absent (noisy
# expert demonstrations of pointmaze-medium task 1, OGBench's npz layout), train DFC offline on it
# at CPU scale (cpu-small preset) with evaluation in the simulated env every 1000 steps, evaluate
# the final policy on 50 episodes, and draw the learning curves and the evaluation trajectories.
# About 3 minutes on a 2-core machine. Run from the repository root after building.
#
#   deploy/quickstart.sh [RUN_DIR]      (default runs/quickstart)
set -euo pipefail

DFC=${DFC:-build/deploy/dfc}
RUN=${1:-runs/quickstart}
ENV=pointmaze-medium-navigate-singletask-task1-v0
DATA=runs/data/pointmaze-medium-task1-demos.npz
STEPS=${STEPS:-3000}

if [[ ! -x "$DFC" ]]; then
  echo "quickstart: $DFC not found; build first: cmake -S . -B build && cmake --build build -j2" >&2
  exit 1
fi
mkdir -p runs/data
if [[ ! -f "$DATA" ]]; then
  "$DFC" dataset generate --env "$ENV" --kind task --episodes 100 --episode-steps 501 --seed 0 \
    --out "$DATA"
fi
"$DFC" dataset info "$DATA" --env "$ENV"
rm -rf "$RUN"
"$DFC" train --agent dfc --dataset "$DATA" --env "$ENV" \
  --preset ogbench/pointmaze-medium-navigate --preset cpu-small --steps "$STEPS" \
  --set eval_every=1000 --set eval_episodes=20 --set log_every=100 --set checkpoint_every=1000 \
  --out "$RUN"
"$DFC" eval --checkpoint "$RUN" --episodes 50 --trajectories "$RUN/eval-trajectories.npz" \
  --json > "$RUN/final-eval.json"
"$DFC" plot curves "$RUN" --out "$RUN/curves.png" > /dev/null
"$DFC" plot trajectories "$RUN/eval-trajectories.npz" --env "$ENV" \
  --out "$RUN/eval-trajectories.png" > /dev/null
echo
echo "quickstart done: $RUN"
echo "  final evaluation (50 episodes): $(cat "$RUN/final-eval.json")"
echo "  learning curves:  $RUN/curves.png, $RUN/curves-return.png, $RUN/curves-metrics.png"
echo "  trajectories:     $RUN/eval-trajectories.png"
echo "  metrics:          $RUN/metrics.csv, $RUN/eval.csv; checkpoints in $RUN/checkpoints"
