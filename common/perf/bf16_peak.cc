#include "common/perf/bf16_peak.h"

#include "common/nn/isa.h"
#include "common/perf/peak_timing.h"

#if DFC_X86_KERNELS
#include <immintrin.h>
#endif

namespace dfc::perf {
namespace {

constexpr long kIterations = 4'000'000;  // x 16 chains x 64 FLOP = 4.1 GFLOP, ~10 ms per core

#if DFC_X86_KERNELS
constexpr int kChains = 16;
// The chains accumulate a * b with a, b small so that they stay finite and normal (a denormal
// would be flushed, not slowed, but keep the values ordinary).
__attribute__((target("avx512f,avx512bf16"))) float ChainsAvx512Bf16(long iterations, float seed) {
  __m512 acc[kChains];
  for (int i = 0; i < kChains; ++i) acc[i] = _mm512_set1_ps(seed + 0.01f * i);
  const __m512bh a = (__m512bh)_mm512_set1_epi32(0x3A833A83);  // bf16 ~0.001 twice
  const __m512bh b = (__m512bh)_mm512_set1_epi32(0x3A833A83);
  for (long it = 0; it < iterations; ++it) {
#pragma GCC unroll 16
    for (int i = 0; i < kChains; ++i) acc[i] = _mm512_dpbf16_ps(acc[i], a, b);
  }
  __m512 sum = acc[0];
  for (int i = 1; i < kChains; ++i) sum = _mm512_add_ps(sum, acc[i]);
  return _mm512_reduce_add_ps(sum);
}
#endif

}  // namespace

Bf16Peak MeasureBf16Peak(int threads, int repetitions) {
  Bf16Peak peak;
  peak.threads = threads;
#if DFC_X86_KERNELS
  if (!nn::CpuHasIsa(nn::KernelIsa::kAvx512Bf16)) return peak;
  peak.available = true;
  const PeakTiming best =
      BestChainRate(threads, repetitions, kIterations,
                    64.0 * kChains * static_cast<double>(kIterations), ChainsAvx512Bf16);
  peak.gflops = best.gflops;
  peak.seconds = best.seconds;
#else
  (void)repetitions;
#endif
  return peak;
}

}  // namespace dfc::perf
