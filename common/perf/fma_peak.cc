#include "common/perf/fma_peak.h"

#include "common/check.h"
#include "common/nn/simd_portable.h"
#include "common/perf/peak_timing.h"

#if DFC_X86_KERNELS
#include <immintrin.h>
#endif

namespace dfc::perf {
namespace {

constexpr long kIterations = 8'000'000;  // x 16 chains x 16 lanes x 2 FLOP = 4.1 GFLOP, ~18 ms

// The seed values keep the chains away from denormals and overflow: x = x * a + b converges.
#if DFC_X86_KERNELS
constexpr int kAvx512Chains = 16;
__attribute__((target("avx512f"))) float ChainsAvx512(long iterations, float seed) {
  __m512 acc[kAvx512Chains];
  for (int i = 0; i < kAvx512Chains; ++i) acc[i] = _mm512_set1_ps(seed + 0.01f * i);
  const __m512 a = _mm512_set1_ps(0.999f), b = _mm512_set1_ps(0.001f);
  for (long it = 0; it < iterations; ++it) {
#pragma GCC unroll 16
    for (int i = 0; i < kAvx512Chains; ++i) acc[i] = _mm512_fmadd_ps(acc[i], a, b);
  }
  __m512 sum = acc[0];
  for (int i = 1; i < kAvx512Chains; ++i) sum = _mm512_add_ps(sum, acc[i]);
  return _mm512_reduce_add_ps(sum);
}

constexpr int kAvx2Chains = 12;
__attribute__((target("avx2,fma"))) float ChainsAvx2(long iterations, float seed) {
  __m256 acc[kAvx2Chains];
  for (int i = 0; i < kAvx2Chains; ++i) acc[i] = _mm256_set1_ps(seed + 0.01f * i);
  const __m256 a = _mm256_set1_ps(0.999f), b = _mm256_set1_ps(0.001f);
  for (long it = 0; it < iterations; ++it) {
#pragma GCC unroll 12
    for (int i = 0; i < kAvx2Chains; ++i) acc[i] = _mm256_fmadd_ps(acc[i], a, b);
  }
  __m256 sum = acc[0];
  for (int i = 1; i < kAvx2Chains; ++i) sum = _mm256_add_ps(sum, acc[i]);
  alignas(32) float lanes[8];
  _mm256_store_ps(lanes, sum);
  float total = 0;
  for (float v : lanes) total += v;
  return total;
}
#endif

constexpr int kPortableChains = 12;
float ChainsPortable(long iterations, float seed) {
  using V = nn::simd::Portable;
  V::Reg acc[kPortableChains];
  for (int i = 0; i < kPortableChains; ++i) acc[i] = V::Set1(seed + 0.01f * i);
  const V::Reg a = V::Set1(0.999f), b = V::Set1(0.001f);
  for (long it = 0; it < iterations; ++it) {
#pragma GCC unroll 12
    for (int i = 0; i < kPortableChains; ++i) acc[i] = V::Fmadd(acc[i], a, b);
  }
  V::Reg sum = acc[0];
  for (int i = 1; i < kPortableChains; ++i) sum = V::Add(sum, acc[i]);
  return V::ReduceAdd(sum);
}

}  // namespace

FmaPeak MeasureFmaPeak(int threads, int repetitions) {
  return MeasureFmaPeak(threads, repetitions, nn::ActiveIsa());
}

FmaPeak MeasureFmaPeak(int threads, int repetitions, nn::KernelIsa isa) {
  DFC_CHECK(nn::CpuHasIsa(isa)) << "this CPU lacks " << nn::KernelIsaName(isa);
  FmaPeak peak;
  peak.threads = threads;
  isa = nn::Fp32Isa(isa);  // avx512_bf16's float FMAs are avx512's
  peak.isa = nn::KernelIsaName(isa);
  int lanes = 4, chains = kPortableChains;
  float (*run)(long, float) = ChainsPortable;
#if DFC_X86_KERNELS
  if (isa == nn::KernelIsa::kAvx512) {
    run = ChainsAvx512;
    lanes = 16;
    chains = kAvx512Chains;
  } else if (isa == nn::KernelIsa::kAvx2) {
    run = ChainsAvx2;
    lanes = 8;
    chains = kAvx2Chains;
  }
#endif
  // About the same ~18 ms of work per repetition on every ISA.
  const long iterations = kIterations * 16 * 16 / (lanes * chains);
  const PeakTiming best =
      BestChainRate(threads, repetitions, iterations,
                    2.0 * chains * lanes * static_cast<double>(iterations), run);
  peak.gflops = best.gflops;
  peak.seconds = best.seconds;
  return peak;
}

}  // namespace dfc::perf
