// Measures this machine's float32 FMA peak: the ceiling every GEMM figure is reported against, in
// the same run (perf.md section 1: 231 GFLOP/s per Zen 5 core with AVX-512, half that with AVX2).
//
// Each thread runs 16 independent chains of packed FMAs (enough to cover the FMA latency on two
// pipes) for a fixed count; the result is total FLOPs over the wall time of the slowest thread.
#pragma once

#include <string>

namespace dfc::perf {

struct FmaPeak {
  std::string isa;  // "avx512", "avx2" or "scalar"
  int threads = 0;
  double seconds = 0;
  double gflops = 0;
};

// Runs on `threads` OpenMP threads with the widest FMA the CPU has; takes ~0.1 s per repetition
// and reports the best of `repetitions` (a peak is a maximum, not a typical value).
FmaPeak MeasureFmaPeak(int threads, int repetitions = 5);

}  // namespace dfc::perf
