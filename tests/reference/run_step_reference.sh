#!/usr/bin/env bash
# One StepReference ctest: `dfc trace` with the given flags into a fresh file, then the PyTorch
# reference on it. Fails when either fails, or when Debian's python3-torch is missing (CI installs
# it: deploy/install-deps.sh).
#   run_step_reference.sh DFC_BINARY TRACE_FILE [dfc trace flags...]
set -euo pipefail
dfc="$1"
trace="$2"
shift 2
here="$(cd "$(dirname "$0")" && pwd)"
python=/usr/bin/python3  # Debian's: python3-torch installs for it, not for other interpreters
if ! "$python" -c 'import torch, numpy' 2>/dev/null; then
  echo "run_step_reference: $python cannot import torch and numpy;" \
    "install Debian's python3-torch (deploy/install-deps.sh does)" >&2
  exit 1
fi
mkdir -p "$(dirname "$trace")"
rm -f "$trace"
"$dfc" trace "$@" --out "$trace"
"$python" "$here/step_reference.py" "$trace"
