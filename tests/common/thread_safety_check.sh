#!/usr/bin/env bash
# Runs clang's -Wthread-safety analysis over the files whose classes carry lock annotations
# (common/thread_annotations.h), as errors; then checks that the analysis is live by compiling a
# read of a guarded member without its lock, which must fail. Needs clang++ (deploy/install-deps.sh
# installs it); the build itself uses g++, for which the annotations are no-ops.
#   tests/common/thread_safety_check.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
SRC=$1
BUILD=$2
CLANG=${CLANG:-clang++}
if ! command -v "$CLANG" > /dev/null; then
  echo "thread_safety_check: $CLANG not found; install clang (deploy/install-deps.sh does)" >&2
  exit 1
fi
FLAGS=(-std=c++20 -fsyntax-only -fopenmp -Wthread-safety -Werror=thread-safety
       -I"$SRC" -I"$BUILD" -isystem /usr/include/eigen3)
ANNOTATED=(replay/table.cc common/transport/in_process.cc)
for f in "${ANNOTATED[@]}"; do
  "$CLANG" "${FLAGS[@]}" "$SRC/$f"
  echo "thread_safety_check: $f: clean"
done
# The control: unlocked access to a guarded member must be reported.
probe=$(mktemp --suffix=.cc)
trap 'rm -f "$probe"' EXIT
cat > "$probe" <<'CC'
#include "common/mutex.h"
struct Counter {
  dfc::Mutex mu;
  int n DFC_GUARDED_BY(mu) = 0;
  int Unlocked() { return n; }
};
int main() { Counter c; return c.Unlocked(); }
CC
if "$CLANG" "${FLAGS[@]}" "$probe" 2> /dev/null; then
  echo "thread_safety_check: the analysis missed an unlocked read of a guarded member" >&2
  exit 1
fi
echo "thread_safety_check: the analysis reports an unlocked read (control)"
