#!/usr/bin/env bash
# Side-by-side step timings: dfc's agents against the PyTorch reference of ../shared/bench
# (fql_dfc_step.py: FQL, and DFC with an M-output quantile head, at the paper's size), in one run so
# the ratios are measured on the same machine state. Not part of CI (it needs python3-torch and
# downloads Debian's OpenBLAS .deb, unpacked under /tmp, not installed).
#   bash tests/bench/compare_torch.sh [build-dir]
set -euo pipefail
cd "$(dirname "$0")/../.."
BUILD="${1:-build}"
REF_DIR="${DFC_SHARED:-../shared}/bench"
[ -f "$REF_DIR/fql_dfc_step.py" ] || { echo "compare_torch: no $REF_DIR/fql_dfc_step.py" >&2; exit 1; }
dpkg-query -W -f='${Status}' python3-torch 2>/dev/null | grep -q 'install ok installed' ||
  { echo "compare_torch: needs Debian's python3-torch (apt-get install python3-torch)" >&2; exit 1; }
bash "$REF_DIR/setup_openblas.sh" >/dev/null
# The reference's strongest setup here (notes/perf.md section 3): OpenBLAS AVX-512 kernels and tuned
# malloc, set for the reference only.
ref() {
  env LD_LIBRARY_PATH=/tmp/openblas-omp/usr/lib/x86_64-linux-gnu/openblas-openmp \
      OPENBLAS_CORETYPE=SkylakeX MALLOC_MMAP_THRESHOLD_=33554432 MALLOC_TRIM_THRESHOLD_=1073741824 \
      /usr/bin/python3 "$REF_DIR/fql_dfc_step.py" "$@" 2>&1 | grep RESULT
}
for threads in 1 2; do
  ref --algo fql --threads "$threads" --warmup 3 --steps 15
  "$BUILD/deploy/dfc" bench step --agent fql --threads "$threads" --steps 15 2>/dev/null
done
ref --algo dfc --threads 2 --warmup 1 --steps 4
"$BUILD/deploy/dfc" bench step --agent dfc --set main_critic=quantile_head --threads 2 --steps 4 2>/dev/null
