#!/usr/bin/env bash
# Reproduces docs/results.md, "matmul_precision: fp32 against bf16_inference": DFC trained with
# the gradient-free products in float32 and in bfloat16 (docs/performance.md, "bf16 dot
# products"), everything else equal (same seeds, data, config), at CPU scale (cpu-small):
#   - pointmaze-risky-v0: offline (`dfc train`, final 50-episode evaluation), offline-to-online
#     (`dfc launch --init-from` the offline run, 2 actors), and both critics' return distribution
#     at the risky fork against Monte Carlo truth (`dfc inspect --rollouts`, W1);
#   - antmaze-medium-navigate-singletask-task1-v0 on data dfc's walker generates: one `dfc launch`
#     per run, offline then online; its offline result is the evaluation at the switch, its online
#     result the one at the end.
# Run from the repository root after building:
#
#   deploy/experiments/bf16.sh [OUT]          (default runs/bf16)
#
# Knobs: SEEDS ("0 1 2"), PRECISIONS ("fp32 bf16_inference"), STEPS / ONLINE (risky offline and
# online steps, 3000 / 2000), ANT_OFFLINE / ANT_ONLINE (3000 / 3000), ANT_EPISODES (1000),
# ROLLOUTS (fork truth, 1000), JOBS (parallel offline runs, 2), SECTIONS ("risky o2o fork ant
# tables"). bf16_inference needs a CPU with AVX512_BF16 (elsewhere the runs fall back to fp32 and
# say so in their logs: the comparison is then void, and the tables say which kernel set ran).
set -euo pipefail

DFC=${DFC:-build/deploy/dfc}
OUT=${1:-runs/bf16}
SEEDS=${SEEDS:-"0 1 2"}
PRECISIONS=${PRECISIONS:-"fp32 bf16_inference"}
STEPS=${STEPS:-3000}
ONLINE=${ONLINE:-2000}
ANT_OFFLINE=${ANT_OFFLINE:-3000}
ANT_ONLINE=${ANT_ONLINE:-3000}
ANT_EPISODES=${ANT_EPISODES:-1000}
ROLLOUTS=${ROLLOUTS:-1000}
JOBS=${JOBS:-2}
SECTIONS=${SECTIONS:-"risky o2o fork ant tables"}
has() { [[ " $SECTIONS " == *" $1 "* ]]; }
export OMP_WAIT_POLICY=passive

RISKY=pointmaze-risky-v0
ANT=antmaze-medium-navigate-singletask-task1-v0
D="$OUT/data"
mkdir -p "$D"
[[ -f "$D/risky.npz" ]] || "$DFC" dataset generate --env "$RISKY" --seed 0 --out "$D/risky.npz" > /dev/null
if has ant && [[ ! -f "$D/antmaze.npz" ]]; then
  "$DFC" dataset generate --env antmaze-medium-navigate-v0 --episodes "$ANT_EPISODES" --seed 0 \
    --out "$D/antmaze.npz" > /dev/null
fi

runs=()
for seed in $SEEDS; do
  for p in $PRECISIONS; do runs+=("$p|$seed"); done
done

final_eval() {  # RUN
  OMP_NUM_THREADS=1 "$DFC" eval --checkpoint "$1" --episodes 50 --seed 1000 --json \
    > "$1/final.json.tmp" 2> "$1/final.log" && mv "$1/final.json.tmp" "$1/final.json"
}

risky_run() {  # "precision|seed[|dir|extra --set values]"
  IFS='|' read -r p seed dir extra <<< "$1"
  local run="$OUT/${dir:-risky}/dfc-$p-s$seed" sets=()
  for e in $extra; do sets+=(--set "$e"); done
  [[ -f "$run/final.json" ]] && return
  rm -rf "$run"
  mkdir -p "$(dirname "$run")"
  OMP_NUM_THREADS=1 "$DFC" train --agent dfc --dataset "$D/risky.npz" --env "$RISKY" \
    --preset ogbench/pointmaze-medium-navigate --preset cpu-small --steps "$STEPS" \
    --set seed="$seed" --set matmul_precision="$p" --set eval_every=1000 --set eval_episodes=20 \
    --set log_every=250 "${sets[@]}" --out "$run" > /dev/null 2> "$run.log" ||
    { echo "failed: $run (see $run.log)"; return; }
  final_eval "$run"
  echo "${dir:-risky}: $run $(sed 's/.*"success":\([0-9.]*\).*/success \1/' "$run/final.json")"
}

o2o_run() {  # "precision|seed|domain"
  IFS='|' read -r p seed domain <<< "$1"
  local from="$OUT/risky/dfc-$p-s$seed" run="$OUT/o2o/dfc-$p-s$seed"
  [[ -f "$run/final.json" ]] && return
  [[ -d "$from/checkpoints" ]] || { echo "skipped: $run (no offline run $from)"; return; }
  rm -rf "$run"
  mkdir -p "$(dirname "$run")"
  "$DFC" launch --env "$RISKY" --agent dfc --dataset "$D/risky.npz" \
    --preset ogbench/pointmaze-medium-navigate --preset cpu-small --set seed="$seed" \
    --set matmul_precision="$p" --set eval_every=1000 --set eval_episodes=20 \
    --init-from "$from" --offline-steps "$STEPS" --online-steps "$ONLINE" --actors 2 \
    --learner-threads 1 --domain "$domain" --tag "bf16-o2o-$p-s$seed" --out "$run" > "$run.log" 2>&1 ||
    { echo "failed: $run (see $run.log)"; return; }
  final_eval "$run"
  echo "o2o: $run $(sed 's/.*"success":\([0-9.]*\).*/success \1/' "$run/final.json")"
}

ant_run() {  # "precision|seed|domain"
  IFS='|' read -r p seed domain <<< "$1"
  local run="$OUT/ant/dfc-$p-s$seed"
  if [[ -f "$run/eval.csv" ]] && grep -q ",1$" "$run/eval.csv"; then return; fi
  rm -rf "$run"
  mkdir -p "$(dirname "$run")"
  "$DFC" launch --env "$ANT" --dataset "$D/antmaze.npz" --agent dfc \
    --preset ogbench/antmaze-large-navigate --preset cpu-small --set seed="$seed" \
    --set matmul_precision="$p" --set eval_every="$ANT_OFFLINE" --set eval_episodes=20 \
    --actors 2 --offline-steps "$ANT_OFFLINE" --online-steps "$ANT_ONLINE" --domain "$domain" \
    --tag "bf16-ant-$p-s$seed" --out "$run" > "$run.log" 2>&1 || echo "failed: $run (see $run.log)"
  echo "ant: $run"
}
export -f final_eval risky_run o2o_run ant_run
export DFC OUT D STEPS ONLINE ANT_OFFLINE ANT_ONLINE RISKY ANT

if has risky; then
  printf '%s\n' "${runs[@]}" | xargs -P "$JOBS" -I{} bash -c 'risky_run "$@"' _ {}
fi
# One launch at a time per section, each on a domain of its own above the tests' (20-219: a
# test capping its participants can then meet no run of this script) and a tag of its own.
if has o2o; then
  for r in "${runs[@]}"; do echo "$r|225"; done | xargs -I{} bash -c 'o2o_run "$@"' _ {}
fi
if has fork; then
  # The fork's critics are trained as in docs/results.md's "The return distribution at the risky
  # fork": discount 0.95 and target tau 0.05, so that 3,000 steps bring them near their fixed
  # point (at 0.99 the values after 3,000 steps are still a fifth of the truth's).
  for r in "${runs[@]}"; do echo "$r|forkrun|discount=0.95 target_tau=0.05"; done |
    xargs -P "$JOBS" -I{} bash -c 'risky_run "$@"' _ {}
  FORK_OBS=0,0  # the centre of the start cell (1, 1): the shortcut goes +x, the detour +y
  mkdir -p "$OUT/fork"
  for r in "${runs[@]}"; do
    IFS='|' read -r p seed <<< "$r"
    for a in shortcut:1,0 detour:0,1; do
      f="$OUT/fork/dfc-$p-s$seed-${a%%:*}"
      [[ -f "$f.json" || ! -d "$OUT/forkrun/dfc-$p-s$seed/checkpoints" ]] && continue
      OMP_NUM_THREADS=1 "$DFC" inspect --checkpoint "$OUT/forkrun/dfc-$p-s$seed" --obs "$FORK_OBS" \
        --action "${a#*:}" --calls 32 --rollouts "$ROLLOUTS" --seed 5000 --json \
        > "$f.json.tmp" 2> /dev/null && mv "$f.json.tmp" "$f.json"
    done
  done
fi
if has ant; then
  for r in "${runs[@]}"; do echo "$r|226"; done | xargs -I{} bash -c 'ant_run "$@"' _ {}
fi

if has tables; then
  python3 "$(dirname "$0")/bf16_tables.py" "$OUT" "$SEEDS" "$PRECISIONS" "$ANT_OFFLINE"
fi
