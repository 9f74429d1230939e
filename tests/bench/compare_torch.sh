#!/usr/bin/env bash
# Side-by-side step timings: dfc's agents against a PyTorch reference kept outside this repository
# ($DFC_SHARED/bench, default ../shared/bench: fql_dfc_step.py, FQL and DFC with an M-output
# quantile head, at the paper's size), in one run so the ratios are measured on the same machine
# state. Not part of CI (it needs python3-torch and downloads Debian's OpenBLAS .deb, unpacked
# under /tmp, not installed). Each case alternates the reference and dfc ROUNDS times (default 2)
# and prints the ratio of every round.
#   [ROUNDS=3] [BF16=0] bash tests/bench/compare_torch.sh [build-dir]   (BF16=0: no bf16 cases)
set -euo pipefail
cd "$(dirname "$0")/../.."
BUILD="${1:-build}"
REF_DIR="${DFC_SHARED:-../shared}/bench"
[ -f "$REF_DIR/fql_dfc_step.py" ] || { echo "compare_torch: no $REF_DIR/fql_dfc_step.py" >&2; exit 1; }
dpkg-query -W -f='${Status}' python3-torch 2>/dev/null | grep -q 'install ok installed' ||
  { echo "compare_torch: needs Debian's python3-torch (apt-get install python3-torch)" >&2; exit 1; }
bash "$REF_DIR/setup_openblas.sh" >/dev/null
# The reference's strongest setup here (docs/performance.md, "A gradient step: `dfc bench step` and
# the PyTorch reference"): OpenBLAS's kernels for this CPU (SkylakeX on AVX-512, Haswell on AVX2:
# OpenBLAS's own core types for them) and tuned malloc, set for the reference only. DFC_KERNELS
# passes through to dfc (e.g. DFC_KERNELS=avx2 on an AVX-512 host gives dfc's AVX2 set, and then the
# reference gets Haswell too, the same ISA for both).
if [ "${DFC_KERNELS:-auto}" = avx2 ] || ! grep -qw avx512f /proc/cpuinfo; then
  CORETYPE=Haswell
else
  CORETYPE=SkylakeX
fi
echo "compare_torch: OpenBLAS core type $CORETYPE for the reference; dfc kernels ${DFC_KERNELS:-auto}"
ref() {
  env LD_LIBRARY_PATH=/tmp/openblas-omp/usr/lib/x86_64-linux-gnu/openblas-openmp \
      OPENBLAS_CORETYPE=$CORETYPE MALLOC_MMAP_THRESHOLD_=33554432 MALLOC_TRIM_THRESHOLD_=1073741824 \
      /usr/bin/python3 "$REF_DIR/fql_dfc_step.py" "$@" 2>&1 | grep RESULT
}
ours() { "$BUILD/deploy/dfc" bench step "$@" 2>/dev/null; }
# One case: reference and dfc alternately, ROUNDS times (the host's load drifts by 5-20 % over
# minutes, so each ratio compares two runs seconds apart), then each round's ratio.
ROUNDS="${ROUNDS:-2}"
compare() {
  local label="$1" ref_args="$2" our_args="$3" ratios=""
  for ((round = 1; round <= ROUNDS; round++)); do
    local r o
    r="$(ref $ref_args)"
    o="$(ours $our_args)"
    echo "$r"
    echo "$o"
    local rms oms
    rms="$(sed -E 's/.*median ([0-9.]+) ms\/step.*/\1/' <<<"$r")"
    oms="$(sed -E 's/.*: +([0-9.]+) ms\/step.*/\1/' <<<"$o")"
    ratios="$ratios $(awk -v a="$rms" -v b="$oms" 'BEGIN { printf "%.2f", a / b }')x"
  done
  echo "RATIO $label (reference / dfc, per round):$ratios"
}
compare "fql 1 thread" "--algo fql --threads 1 --warmup 3 --steps 15" "--agent fql --threads 1 --steps 15"
compare "fql 2 threads" "--algo fql --threads 2 --warmup 3 --steps 15" "--agent fql --threads 2 --steps 15"
compare "dfc quantile head 2 threads" "--algo dfc --threads 2 --warmup 1 --steps 4" \
  "--agent dfc --set main_critic=quantile_head --threads 2 --steps 4"
# matmul_precision=bf16_inference (docs/performance.md, "bf16 dot products"): dfc's gradient-free
# products in bf16, the reference in float32 as above (the ratio is labelled so). On a kernel set
# without bf16 dot products dfc falls back to fp32 and its bench header says so.
if [ "${BF16:-1}" = 1 ]; then
  compare "fql 2 threads, dfc bf16_inference / reference fp32" \
    "--algo fql --threads 2 --warmup 3 --steps 15" \
    "--agent fql --set matmul_precision=bf16_inference --threads 2 --steps 15"
  compare "dfc quantile head 2 threads, dfc bf16_inference / reference fp32" \
    "--algo dfc --threads 2 --warmup 1 --steps 4" \
    "--agent dfc --set main_critic=quantile_head --set matmul_precision=bf16_inference --threads 2 --steps 4"
fi
