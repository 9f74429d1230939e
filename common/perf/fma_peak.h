// Measures this machine's float32 FMA peak on one kernel set's ISA (common/nn/isa.h): the ceiling
// every GEMM figure of that set is reported against, in the same run (docs/performance.md, "The
// machine, and how to read the figures": 231 GFLOP/s per Zen 5 core with AVX-512, half that with
// AVX2; about 90 per Zen 3 core with AVX2).
//
// Each thread runs independent chains of packed FMAs for a fixed count: 16 on avx512 (32 zmm
// registers), 12 on avx2 and portable (16 registers: 16 chains and two constants would spill, and
// read a peak too low: Eigen's GEMM measured 106 % of it), enough to cover the FMA latency on two
// pipes. portable is a multiply and an add (no FMA on x86-64's baseline), counted as 2 FLOP. The
// result is total FLOPs over the wall time of the slowest thread.
#pragma once

#include <string>

#include "common/nn/isa.h"

namespace dfc::perf {

struct FmaPeak {
  std::string isa;  // "avx512", "avx2" or "portable"
  int threads = 0;
  double seconds = 0;
  double gflops = 0;
};

// Runs on `threads` OpenMP threads with the active kernel set's ISA (or `isa`, which the CPU must
// have); takes ~0.1 s per repetition and reports the best of `repetitions` (a peak is a maximum,
// not a typical value).
FmaPeak MeasureFmaPeak(int threads, int repetitions = 5);
FmaPeak MeasureFmaPeak(int threads, int repetitions, nn::KernelIsa isa);

}  // namespace dfc::perf
