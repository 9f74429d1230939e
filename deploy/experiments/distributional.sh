#!/usr/bin/env bash
# Reproduces "Where a distributional critic should matter" in docs/results.md: FQL, DFC and the
# paper's ablations FC and DC on three tasks chosen so that the return distribution, stochastic
# transitions or stitching matter, offline and offline-to-online, at CPU scale (cpu-small):
#   - pointmaze-risky-v0: a risky shortcut (random -50 penalties, multimodal return) beside a
#     deterministic detour; demonstrations of both routes;
#   - pointmaze-teleport-navigate-singletask-task1-v0: OGBench's teleport maze, whose teleporters
#     send the point to one of three exits at random; demonstrations of task 1 that either walk
#     around the teleporters or go through them;
#   - pointmaze-tworoute-v0 with stitch data: every episode of the data ends 4 cells from where it
#     started, the task's route is 8 cells, so success needs stitching.
# Then DFC's two critics at the risky fork against Monte Carlo rollouts (dfc inspect --rollouts),
# with the paper's Huber kappa = 1 and with a small kappa, and the same on a one-step bimodal
# +-1 return where the difference is visible (a numpy-written dataset whose truth is known).
#
#   deploy/experiments/distributional.sh [OUT]          (default runs/distributional)
#
# The offline-only control: the same runs trained offline for STEPS + ONLINE steps, so that the
# offline-to-online table compares equal numbers of gradient steps (section "control").
# Every final policy is evaluated with `dfc eval --trajectories`, and the tables count the
# episodes that enter the risky maze's shortcut from those files.
#
# Knobs: SEEDS ("0 1 2"), STEPS (offline steps, 3000), ONLINE (online steps, 2000), JOBS
# (parallel runs, 2), AGENTS ("fql dfc fc dc"), TASKS (the three above), SMALL_KAPPA (0.01),
# ROLLOUTS (1000), SECTIONS ("offline o2o control fork forklong bandit stitch tables": any
# subset, in that order), FORK_LONG_STEPS (12000).
set -euo pipefail

DFC=${DFC:-build/deploy/dfc}
OUT=${1:-runs/distributional}
SEEDS=${SEEDS:-"0 1 2"}
STEPS=${STEPS:-3000}
ONLINE=${ONLINE:-2000}
AGENTS=${AGENTS:-"fql dfc fc dc"}
JOBS=${JOBS:-2}
SMALL_KAPPA=${SMALL_KAPPA:-0.01}
ROLLOUTS=${ROLLOUTS:-1000}
SECTIONS=${SECTIONS:-"offline o2o control fork forklong bandit stitch tables"}
FORK_LONG_STEPS=${FORK_LONG_STEPS:-12000}
has() { [[ " $SECTIONS " == *" $1 "* ]]; }
export OMP_WAIT_POLICY=passive

RISKY=pointmaze-risky-v0
TELEPORT=pointmaze-teleport-navigate-singletask-task1-v0
STITCH=pointmaze-tworoute-v0
D="$OUT/data"
mkdir -p "$D"
gen() {  # file, then dfc dataset generate's arguments
  local file=$1
  shift
  [[ -f "$file" ]] || "$DFC" dataset generate "$@" --seed 0 --out "$file" > /dev/null
}
gen "$D/risky.npz" --env "$RISKY"
gen "$D/teleport-task.npz" --env "$TELEPORT" --kind task
gen "$D/tworoute-stitch.npz" --env "$STITCH" --kind stitch --episodes 1000

TASKS=${TASKS:-"$RISKY $TELEPORT $STITCH"}
declare -A DATA=(["$RISKY"]="$D/risky.npz" ["$TELEPORT"]="$D/teleport-task.npz"
                 ["$STITCH"]="$D/tworoute-stitch.npz")

# task|dataset|label|agent|extra --set (may be empty)
runs=()
for seed in $SEEDS; do
  for agent in $AGENTS; do
    for task in $TASKS; do runs+=("$task|${DATA[$task]}|$agent|$agent||$seed"); done
  done
done

# The final policy's evaluation: 50 episodes, seed 1000, with the episodes' trajectories.
final_eval() {  # RUN
  OMP_NUM_THREADS=1 "$DFC" eval --checkpoint "$1" --episodes 50 --seed 1000 --json \
    --trajectories "$1/final-trajectories.npz" > "$1/final.json.tmp" 2> /dev/null &&
    mv "$1/final.json.tmp" "$1/final.json"
}

# An offline run under $OUT/$RUNDIR (default offline) of $STEPS steps.
offline_run() {  # "task|dataset|label|agent|extra|seed"
  IFS='|' read -r env data label agent extra seed <<< "$1"
  local run="$OUT/${RUNDIR:-offline}/$env/$label-s$seed"
  [[ -f "$run/final.json" ]] && return
  rm -rf "$run"
  mkdir -p "$(dirname "$run")"
  local sets=(--set seed="$seed" --set eval_every=1000 --set eval_episodes=20 --set log_every=250)
  [[ -n "$extra" ]] && for e in $extra; do sets+=(--set "$e"); done
  OMP_NUM_THREADS=1 "$DFC" train --agent "$agent" --dataset "$data" ${env:+--env "$env"} \
    --preset ogbench/pointmaze-medium-navigate --preset cpu-small --steps "$STEPS" "${sets[@]}" \
    --out "$run" > /dev/null 2> "$run.log" || { echo "failed: $run (see $run.log)"; return; }
  if [[ -z "$env" ]]; then touch "$run/final.json"; return; fi
  final_eval "$run"
  echo "${RUNDIR:-offline}: $run $(sed 's/.*"success":\([0-9.]*\).*/success \1/' "$run/final.json")"
}

# Offline-to-online: dfc launch (replay, learner, 2 actors over DDS) continues each offline run's
# final checkpoint (--init-from) for ONLINE steps, one gradient step per collected transition.
o2o_run() {  # "task|dataset|label|agent|extra|seed|domain"
  IFS='|' read -r env data label agent extra seed domain <<< "$1"
  local from="$OUT/offline/$env/$label-s$seed" run="$OUT/o2o/$env/$label-s$seed"
  [[ -f "$run/final.json" ]] && return
  [[ -d "$from/checkpoints" ]] || { echo "skipped: $run (no offline run $from)"; return; }
  rm -rf "$run"
  mkdir -p "$(dirname "$run")"
  "$DFC" launch --env "$env" --agent "$agent" --dataset "$data" \
    --preset ogbench/pointmaze-medium-navigate --preset cpu-small --set seed="$seed" \
    --set eval_every=1000 --set eval_episodes=20 --init-from "$from" --offline-steps "$STEPS" \
    --online-steps "$ONLINE" --actors 2 --learner-threads 1 --domain "$domain" \
    --tag "o2o-$domain" --out "$run" > "$run.log" 2>&1 || { echo "failed: $run (see $run.log)"; return; }
  final_eval "$run"
  echo "o2o: $run $(sed 's/.*"success":\([0-9.]*\).*/success \1/' "$run/final.json")"
}
export -f final_eval offline_run o2o_run
export DFC OUT STEPS ONLINE

if has offline; then
  printf '%s\n' "${runs[@]}" | xargs -P "$JOBS" -I{} bash -c 'offline_run "$@"' _ {}
fi
if has o2o; then
  domain=100
  for r in "${runs[@]}"; do echo "$r|$((domain++))"; done |
    xargs -P "$JOBS" -I{} bash -c 'o2o_run "$@"' _ {}
fi
# The control: offline only, as many gradient steps as offline + online above.
if has control; then
  printf '%s\n' "${runs[@]}" |
    RUNDIR=control STEPS=$((STEPS + ONLINE)) xargs -P "$JOBS" -I{} bash -c 'offline_run "$@"' _ {}
fi

# The risky fork. With the paper's gamma 0.99 and tau 0.005 the critics hold ~15 Bellman
# backups' worth of value after 3,000 steps (about -16 against a true -100 to -113), far from a
# fixed point; this study shortens the horizon (gamma 0.95) and speeds the targets (tau 0.05) so
# that they converge within the budget, and reads DFC's two critics against rollouts of its own
# policy, at the paper's kappa 1 and at a small kappa.
FORK_OBS=0,0          # the centre of the start cell (1, 1): the shortcut goes +x, the detour +y
# DFC's critics at the fork against rollouts, for both first actions, of the run RISKY/NAME.
inspect_fork() {  # NAME (label-sSEED)
  mkdir -p "$OUT/fork"
  for a in shortcut:1,0 detour:0,1; do
    local f="$OUT/fork/$1-${a%%:*}"
    [[ -f "$f.json" ]] && continue
    OMP_NUM_THREADS=1 "$DFC" inspect --checkpoint "$OUT/offline/$RISKY/$1" --obs "$FORK_OBS" \
      --action "${a#*:}" --calls 32 --rollouts "$ROLLOUTS" --seed 5000 --plot "$f.png" --json \
      > "$f.json.tmp" && mv "$f.json.tmp" "$f.json"
  done
}
if has fork; then
  fork=()
  for seed in $SEEDS; do
    for kappa in 1 "$SMALL_KAPPA"; do
      fork+=("$RISKY|$D/risky.npz|fork-dfc-kappa$kappa|dfc|discount=0.95 target_tau=0.05 huber_kappa=$kappa|$seed")
    done
  done
  printf '%s\n' "${fork[@]}" | xargs -P "$JOBS" -I{} bash -c 'offline_run "$@"' _ {}
  for r in "${fork[@]}"; do
    IFS='|' read -r env data label agent extra seed <<< "$r"
    inspect_fork "$label-s$seed"
  done
fi

# One fork run 4x longer (seed 0, kappa 1): do the critics' distributions tighten with training?
if has forklong; then
  STEPS=$FORK_LONG_STEPS offline_run \
    "$RISKY|$D/risky.npz|fork-long-dfc-kappa1|dfc|discount=0.95 target_tau=0.05 huber_kappa=1|0"
  inspect_fork fork-long-dfc-kappa1-s0
fi

# The one-step bimodal return: r = +-1 with probability 1/2 whatever the action, no bootstrap
# (every transition terminal), so the true Z(s, a) is known. Learning rates 1e-3 (the unit test's,
# tests/learner/agents/learning_test.cc) so that 3,000 steps converge.
if has bandit; then
  [[ -f "$D/bandit.npz" ]] || /usr/bin/python3 - "$D" <<'PY'
import sys, numpy as np
d = sys.argv[1]; rng = np.random.default_rng(0); n = 20000
obs = np.full((n, 1), 0.5, np.float32)
rew = np.where(rng.random(n) < 0.5, -1.0, 1.0).astype(np.float32)
np.savez(d + "/bandit.npz", observations=obs, actions=rng.uniform(-1, 1, (n, 1)).astype(np.float32),
         rewards=rew, next_observations=obs, terminals=np.ones(n, np.float32),
         masks=np.zeros(n, np.float32))
open(d + "/bandit-truth.txt", "w").write("\n".join(["-1"] * 5000 + ["1"] * 5000) + "\n")
PY
  bandit=()
  for kappa in 1 "$SMALL_KAPPA"; do
    bandit+=("|$D/bandit.npz|bandit-dfc-kappa$kappa|dfc|huber_kappa=$kappa critic_lr=1e-3 flow_critic_lr=1e-3|0")
  done
  printf '%s\n' "${bandit[@]}" | xargs -P "$JOBS" -I{} bash -c 'offline_run "$@"' _ {}
  for kappa in 1 "$SMALL_KAPPA"; do
    f="$OUT/bandit/dfc-kappa$kappa"
    mkdir -p "$OUT/bandit"
    "$DFC" inspect --checkpoint "$OUT/offline/bandit-dfc-kappa$kappa-s0" --obs 0.5 --action 0 \
      --calls 32 --truth "$D/bandit-truth.txt" --plot "$f.png" --json > "$f.json"
  done
fi

# Stitching needs values carried across episodes, about 130 steps here; the paper's tau 0.005
# moves the targets by ~15 backups in 3,000 steps. The same runs with tau 0.05.
if has stitch; then
  stitch=()
  for seed in $SEEDS; do
    for agent in $AGENTS; do
      stitch+=("$STITCH|$D/tworoute-stitch.npz|tau0.05-$agent|$agent|target_tau=0.05|$seed")
    done
  done
  printf '%s\n' "${stitch[@]}" | xargs -P "$JOBS" -I{} bash -c 'offline_run "$@"' _ {}
fi

if has tables; then
  /usr/bin/python3 "$(dirname "$0")/distributional_tables.py" "$OUT" "$SEEDS" "$AGENTS" \
    "$TASKS" "$SMALL_KAPPA" "$STEPS" "$ONLINE"
fi
