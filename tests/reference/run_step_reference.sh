#!/usr/bin/env bash
# One StepReference ctest: writes the case's RunConfig text to a file, makes `dfc trace --config`
# trace one step of it into a fresh file, then runs the PyTorch reference, which reads the step's
# hyperparameters from that same config file (never from what dfc says it used). Fails when either
# fails, or when Debian's python3-torch or python3-protobuf is missing (CI installs them:
# deploy/install-deps.sh).
#   run_step_reference.sh DFC_BINARY PROTO_DIR OUT_DIR NAME 'CONFIG TEXT' [dfc trace flags...]
# PROTO_DIR holds learner/config_pb2.py (the build's `protoc --python_out`); the case writes
# OUT_DIR/NAME.config.txt and OUT_DIR/NAME.npz.
set -euo pipefail
dfc="$1"
proto_dir="$2"
out_dir="$3"
name="$4"
config_text="$5"
shift 5
here="$(cd "$(dirname "$0")" && pwd)"
python=/usr/bin/python3  # Debian's: python3-torch installs for it, not for other interpreters
if ! "$python" -c 'import torch, numpy, google.protobuf' 2>/dev/null; then
  echo "run_step_reference: $python cannot import torch, numpy and google.protobuf;" \
    "install Debian's python3-torch and python3-protobuf (deploy/install-deps.sh does)" >&2
  exit 1
fi
mkdir -p "$out_dir"
config="$out_dir/$name.config.txt"
trace="$out_dir/$name.npz"
printf '%s\n' "$config_text" > "$config"
rm -f "$trace"
echo "run_step_reference: $config:"
cat "$config"
"$dfc" trace --config "$config" "$@" --out "$trace"
"$python" "$here/step_reference.py" "$trace" --config "$config" --proto-dir "$proto_dir"
