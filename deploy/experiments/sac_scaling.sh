#!/usr/bin/env bash
# SAC online from scratch on ant-xy-v0 through `dfc launch` with 1, 2 and 4 actors: the learner's
# gradient steps per second and the env steps per second the actors deliver (docs/performance.md,
# "SAC with N actors"). One gradient step per collected transition (UTD 1), so the two rates are
# tied by the replay's rate limiter; the table shows which side limits. Run from the repository
# root after building:
#
#   deploy/experiments/sac_scaling.sh [OUT]       (default runs/sac-scaling)
#
# Knobs: ACTORS (default "1 2 4"), STEPS (online steps, default 6000), WARMUP (default 2000),
# HIDDEN (default 256,256: the walker's networks).
set -euo pipefail

DFC=${DFC:-build/deploy/dfc}
OUT=${1:-runs/sac-scaling}
ACTORS=${ACTORS:-"1 2 4"}
STEPS=${STEPS:-6000}
WARMUP=${WARMUP:-2000}
HIDDEN=${HIDDEN:-256,256}
mkdir -p "$OUT"
echo "CPU: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores"
echo "| actors | learner steps/s | env steps/s | env steps | learner wall s |"
echo "|---:|---:|---:|---:|---:|"
for n in $ACTORS; do
  run="$OUT/actors-$n"
  rm -rf "$run"
  "$DFC" launch --env ant-xy-v0 --agent sac --set hidden_dims="$HIDDEN" --set critic_layer_norm=false \
    --set online_warmup="$WARMUP" --set eval_every=0 --set log_every=500 --actors "$n" \
    --online-steps "$STEPS" --domain $((150 + n)) --out "$run" > "$run.log" 2>&1
  python3 - "$run" "$n" "$STEPS" "$WARMUP" <<'PY'
import csv, re, sys
run, n, steps, warmup = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
rows = list(csv.DictReader(open(f"{run}/metrics.csv")))
# The learner's rate after the warmup (rows past the first log line), from its wall clock.
first, last = rows[0], rows[-1]
learner = (float(last["step"]) - float(first["step"])) / (float(last["wall_s"]) - float(first["wall_s"]))
text = open(f"{run}/logs/replay.log").read()
inserted = int(re.findall(r"transitions_inserted (\d+)", text)[-1])
# Env steps over the learner's wall time (the actors collect the warmup first, then keep pace).
env = inserted / float(last["wall_s"])
print(f"| {n} | {learner:.0f} | {env:.0f} | {inserted} | {float(last['wall_s']):.1f} |")
PY
done
