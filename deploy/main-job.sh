#!/usr/bin/env bash
# The main job, on the built-in default: a short offline-to-online DFC run on a built-in point
# maze with `dfc launch` — the replay server, the learner and 2 actors as separate processes over
# Cyclone DDS on loopback — at CPU scale (cpu-small preset), then its report. The default dataset
# is generated on first use. About 6 minutes on a 2-core machine. Run from the repository root
# after building.
#
#   deploy/main-job.sh [RUN_DIR]      (default runs/main)
#
# Knobs: ENV (default pointmaze-tworoute-v0), AGENT (dfc), OFFLINE / ONLINE steps (5000 / 5000),
# ACTORS (2), PRECISION (agent.matmul_precision: fp32, the default, or bf16_inference: the
# gradient-free products in bf16 where the CPU has AVX512_BF16; docs/presets.md).
set -euo pipefail

DFC=${DFC:-build/deploy/dfc}
RUN=${1:-runs/main}
ENV=${ENV:-pointmaze-tworoute-v0}
AGENT=${AGENT:-dfc}
OFFLINE=${OFFLINE:-5000}
ONLINE=${ONLINE:-5000}
ACTORS=${ACTORS:-2}
PRECISION=${PRECISION:-fp32}

if [[ ! -x "$DFC" ]]; then
  echo "main-job: $DFC not found; build first: cmake -S . -B build && cmake --build build -j2" >&2
  exit 1
fi
mkdir -p runs/data
DATA=runs/data/$ENV.npz
[[ -f "$DATA" ]] || "$DFC" dataset generate --env "$ENV" --seed 0 --out "$DATA"
rm -rf "$RUN"
"$DFC" launch --env "$ENV" --agent "$AGENT" --preset cpu-small --dataset "$DATA" \
  --set eval_every=1000 --set eval_episodes=20 --set log_every=100 \
  --set matmul_precision="$PRECISION" \
  --actors "$ACTORS" --offline-steps "$OFFLINE" --online-steps "$ONLINE" --out "$RUN"
"$DFC" report "$RUN" > /dev/null
echo "  report with figures: $RUN/report/report.md"
