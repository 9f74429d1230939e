#!/usr/bin/env bash
# The one-binary claim (docs/performance.md, "Kernel sets") on CPUs this host need not be: the
# default `dfc` under qemu-user's emulated Haswell (AVX2 + FMA3, no AVX-512) and qemu64 (x86-64's
# baseline: neither AVX nor FMA), whatever CPU runs the test. On each, `dfc selftest kernels` must
# pick the CPU's widest set (avx2 with its 6x16 GEMM kernel; portable with its 5x8 one), pass its
# checks against the double-precision reference, and DFC_KERNELS naming a set the CPU lacks must be
# refused with exit code 2 and the message that names it. qemu64 raises SIGILL on the first AVX
# instruction, so the qemu64 run is also the proof that nothing the process executes (dfc, the
# dynamic linker, the Debian libraries it loads) uses AVX there; the probe, built with -mavx2 -mfma,
# is the control that it does (SIGILL under qemu64, the right value under Haswell). A DFC run
# with matmul_precision=bf16_inference on Haswell (no bf16 dot products there) must train in fp32
# and print the fallback notice exactly once.
#
# Usage: qemu_kernels_test.sh DFC_BINARY AVX2_FMA_PROBE. Exit 0 when every case holds, 1 otherwise
# (qemu-x86_64 missing included: deploy/install-deps.sh installs it, and a skip would hide that).
set -uo pipefail
dfc="$1"
probe="$2"
if ! qemu=$(command -v qemu-x86_64); then
  echo "qemu_kernels_test: qemu-x86_64 not found: install Debian's qemu-user" \
    "(deploy/install-deps.sh installs it)"
  exit 1
fi
echo "qemu_kernels_test: $($qemu --version | head -n 1)"
ulimit -c 0  # qemu writes a core file of a guest that dies by a signal: the control does
failures=0

# run CPU [VAR=VALUE...] PROGRAM [ARGS...]: the program under qemu's CPU model with only these
# DFC_KERNELS-like settings; sets out, rc, label and ms.
run() {
  local cpu=$1
  shift
  local vars=()
  while [[ $1 == *=* ]]; do
    vars+=("$1")
    shift
  done
  label="-cpu $cpu ${vars[*]}${vars[*]:+ }$(basename "$1") ${*:2}"
  local start
  start=$(date +%s%N)
  out=$(env -u DFC_KERNELS "${vars[@]}" "$qemu" -cpu "$cpu" "$@" 2>&1)
  rc=$?
  ms=$((($(date +%s%N) - start) / 1000000))
  # qemu's Haswell model names features TCG leaves out (pcid, x2apic, hle, rtm...): none is AVX2's.
  out=$(grep -v "^qemu-x86_64: warning: TCG doesn't support requested feature" <<< "$out")
}

# check WANT_RC [PATTERN...]: the last run exited with WANT_RC and each extended regex matches a
# line of its output.
check() {
  local want=$1 bad="" p
  shift
  [ "$rc" -eq "$want" ] || bad="exit code $rc, want $want"
  for p in "$@"; do
    grep -qE -- "$p" <<< "$out" || bad="${bad:+$bad; }no line matches /$p/"
  done
  if [ -n "$bad" ]; then
    echo "FAIL ($ms ms) $label: $bad"
    failures=$((failures + 1))
  else
    echo "ok   ($ms ms) $label"
  fi
  sed 's/^/    | /' <<< "$out"
}

# The controls: qemu64 refuses AVX2 / FMA code, Haswell runs it.
run qemu64 "$probe"
check 132 "signal 4|Illegal instruction"
run Haswell "$probe"
check 0 "^avx2 fma probe: 15$"
[ "$rc" -eq 0 ] || echo "    (qemu-user 7.2 or newer emulates AVX2 and FMA3 on -cpu Haswell)"

# AVX2-only: auto picks avx2; avx512 is refused.
run Haswell "$dfc" selftest kernels
check 0 "^dfc selftest kernels: kernel set avx2 \(auto: the widest this CPU has\), GEMM kernel avx2 6x16," \
  "^dfc selftest kernels: all [0-9]+ checks passed on kernel set avx2$"
run Haswell DFC_KERNELS=avx512 "$dfc" selftest kernels
check 2 "^dfc: DFC_KERNELS=avx512: this CPU lacks avx512 \(its widest kernel set is avx2\); unset DFC_KERNELS or set it to auto, or to one of: portable avx2$"

# matmul_precision=bf16_inference where the set has no bf16 dot products (qemu has no AVX-512 at
# all): the run goes on in fp32 and says so once, naming the set and the fix (docs/presets.md).
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$dfc" dataset generate --env pointmaze-tworoute-v0 --episodes 4 --seed 0 --out "$work/d.npz" \
  > /dev/null 2>&1
run Haswell "$dfc" train --agent dfc --dataset "$work/d.npz" --env pointmaze-tworoute-v0 \
  --set hidden_dims=16,16 --set batch_size=16 --set num_return_samples=4 --set flow_steps=2 \
  --set eval_every=0 --steps 3 --set matmul_precision=bf16_inference --out "$work/run"
check 0 "^train: matmul avx2 / fp32 \(bf16_inference requested; avx2 has no bf16 dot products: fp32 runs\)$" \
  "^train: matmul_precision: bf16_inference requested, but the kernel set avx2 has no bf16 dot products: the gradient-free passes run fp32 \(run on a CPU with AVX512_BF16"
notices=$(grep -c "but the kernel set avx2 has no bf16" <<< "$out")
if [ "$notices" -ne 1 ]; then
  echo "FAIL: the fallback notice came $notices times, want once"
  failures=$((failures + 1))
fi

# Neither AVX2 nor FMA: auto picks portable, with no AVX instruction executed; avx2 is refused.
run qemu64 "$dfc" selftest kernels
check 0 "^dfc selftest kernels: kernel set portable \(auto: the widest this CPU has\), GEMM kernel portable 5x8," \
  "^dfc selftest kernels: all [0-9]+ checks passed on kernel set portable$"
run qemu64 DFC_KERNELS=avx2 "$dfc" selftest kernels
check 2 "^dfc: DFC_KERNELS=avx2: this CPU lacks avx2 \(its widest kernel set is portable\); unset DFC_KERNELS or set it to auto, or to one of: portable$"

if [ "$failures" -gt 0 ]; then
  echo "qemu_kernels_test: $failures case(s) failed"
  exit 1
fi
echo "qemu_kernels_test: the one dfc binary runs avx2 on Haswell and portable on qemu64"
