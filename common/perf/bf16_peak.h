// Measures this machine's bf16 dot-product peak (vdpbf16ps, the avx512_bf16 kernel set's
// instruction, common/nn/isa.h): the ceiling the bf16 GEMM's figures are reported against, in the
// same run, as fma_peak.h's is for the float32 ones (docs/performance.md, "bf16 dot products").
//
// Each thread runs 16 independent chains of vdpbf16ps for a fixed count (enough to cover the
// instruction's latency on two pipes); one instruction is 16 lanes x 2 multiply-adds = 64 FLOP.
// The result is total FLOPs over the wall time of the slowest thread.
#pragma once

namespace dfc::perf {

struct Bf16Peak {
  bool available = false;  // false where the CPU has no AVX512_BF16: nothing was measured
  int threads = 0;
  double seconds = 0;
  double gflops = 0;
};

// Runs on `threads` OpenMP threads where the CPU has the avx512_bf16 set (whichever set is active:
// the peak is the machine's); takes ~0.02 s per repetition and reports the best of `repetitions`.
Bf16Peak MeasureBf16Peak(int threads, int repetitions = 5);

}  // namespace dfc::perf
