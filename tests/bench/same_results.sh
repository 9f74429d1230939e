#!/usr/bin/env bash
# Does a change keep the results bit for bit? Trains every agent (and the readings and options
# that take other code paths) for 30 small steps with two dfc binaries, then compares their
# checkpoints' training state byte for byte (tests/bench/same_checkpoint.py: step, tensors,
# counters, rng state and config) and their metrics.csv without the timing columns. For refactors:
# build the old commit's dfc, copy it aside, build the new one, and run
#
#   tests/bench/same_results.sh OLD_DFC NEW_DFC [WORK_DIR]      (THREADS=2 for two threads)
#
# Prints one line per case ("identical" / "DIFFERENT") and exits 1 if any differs.
set -u
OLD=$1
NEW=$2
W=${3:-/tmp/dfc-same-results}
rm -rf "$W"
mkdir -p "$W"
DATA=$W/data.npz
"$NEW" dataset generate --env pointmaze-tworoute-v0 --seed 0 --out "$DATA" > /dev/null 2>&1
# exploration_noise and online_warmup explicit: a checkpoint holds the run's config, and binaries
# since 2026-12-23 record those two resolved instead of -1 (the training is the same).
SMALL=(--set hidden_dims=32,32 --set batch_size=32 --set num_return_samples=8 --set flow_steps=3
       --set eval_every=0 --set log_every=5 --set checkpoint_every=10 --steps 30
       --set exploration_noise=0 --set online_warmup=1)
rc=0
for spec in "fql" "dfc" "fc" "dc" "sac" "dfc --set main_critic=quantile_head" \
            "dc --set main_critic=quantile_head" "fql --set q_agg=min --set normalize_q_loss=true"; do
  name=$(echo "$spec" | tr ' =' '__')
  for side in old new; do
    bin=$OLD
    [[ $side == new ]] && bin=$NEW
    # shellcheck disable=SC2086  # $spec is the agent and its --set flags
    if ! OMP_NUM_THREADS=${THREADS:-1} "$bin" train --dataset "$DATA" --env pointmaze-tworoute-v0 \
        --agent $spec "${SMALL[@]}" --out "$W/$name-$side" > "$W/$name-$side.log" 2>&1; then
      echo "$name: the $side binary failed:"
      tail -3 "$W/$name-$side.log"
      rc=1
    fi
  done
  same=1
  for f in $(cd "$W/$name-old/checkpoints" && ls); do
    # The training state byte for byte; the numerics record newer binaries add (matmul_precision)
    # must say fp32 (same_checkpoint.py).
    python3 "$(dirname "$0")/same_checkpoint.py" "$W/$name-old/checkpoints/$f" \
      "$W/$name-new/checkpoints/$f" || same=0
  done
  python3 - "$W/$name-old/metrics.csv" "$W/$name-new/metrics.csv" << 'PY' || same=0
import csv, sys
def rows(p):
    return [{k: v for k, v in r.items() if k not in ('wall_s', 'steps_per_s')}
            for r in csv.DictReader(open(p))]
a, b = rows(sys.argv[1]), rows(sys.argv[2])
sys.exit(0 if a == b and a else 1)
PY
  echo "$name: $([[ $same == 1 ]] && echo identical || echo DIFFERENT)"
  [[ $same == 1 ]] || rc=1
done
exit $rc
