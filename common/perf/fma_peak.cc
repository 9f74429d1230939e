#include "common/perf/fma_peak.h"

#include <immintrin.h>
#include <omp.h>

#include <algorithm>
#include <chrono>

namespace dfc::perf {
namespace {

constexpr long kIterations = 8'000'000;  // x 16 chains x 16 lanes x 2 FLOP = 4.1 GFLOP, ~18 ms

// The seed values keep the chains away from denormals and overflow: x = x * a + b converges.
__attribute__((target("avx512f"))) float ChainsAvx512(long iterations, float seed) {
  __m512 acc[16];
  for (int i = 0; i < 16; ++i) acc[i] = _mm512_set1_ps(seed + 0.01f * i);
  const __m512 a = _mm512_set1_ps(0.999f), b = _mm512_set1_ps(0.001f);
  for (long it = 0; it < iterations; ++it) {
#pragma GCC unroll 16
    for (int i = 0; i < 16; ++i) acc[i] = _mm512_fmadd_ps(acc[i], a, b);
  }
  __m512 sum = acc[0];
  for (int i = 1; i < 16; ++i) sum = _mm512_add_ps(sum, acc[i]);
  return _mm512_reduce_add_ps(sum);
}

__attribute__((target("avx2,fma"))) float ChainsAvx2(long iterations, float seed) {
  __m256 acc[16];
  for (int i = 0; i < 16; ++i) acc[i] = _mm256_set1_ps(seed + 0.01f * i);
  const __m256 a = _mm256_set1_ps(0.999f), b = _mm256_set1_ps(0.001f);
  for (long it = 0; it < iterations; ++it) {
#pragma GCC unroll 16
    for (int i = 0; i < 16; ++i) acc[i] = _mm256_fmadd_ps(acc[i], a, b);
  }
  __m256 sum = acc[0];
  for (int i = 1; i < 16; ++i) sum = _mm256_add_ps(sum, acc[i]);
  alignas(32) float lanes[8];
  _mm256_store_ps(lanes, sum);
  float total = 0;
  for (float v : lanes) total += v;
  return total;
}

float ChainsScalar(long iterations, float seed) {
  float acc[16];
  for (int i = 0; i < 16; ++i) acc[i] = seed + 0.01f * i;
  for (long it = 0; it < iterations; ++it) {
    for (int i = 0; i < 16; ++i) acc[i] = acc[i] * 0.999f + 0.001f;
  }
  float total = 0;
  for (float v : acc) total += v;
  return total;
}

}  // namespace

FmaPeak MeasureFmaPeak(int threads, int repetitions) {
  FmaPeak peak;
  peak.threads = threads;
  int lanes = 1;
  float (*chains)(long, float) = ChainsScalar;
  if (__builtin_cpu_supports("avx512f")) {
    peak.isa = "avx512";
    chains = ChainsAvx512;
    lanes = 16;
  } else if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) {
    peak.isa = "avx2";
    chains = ChainsAvx2;
    lanes = 8;
  } else {
    peak.isa = "scalar";
  }
  const long iterations = kIterations * 16 / lanes / (lanes == 1 ? 4 : 1);
  float sink[64] = {};            // results kept so the chains are not optimised away
  chains(iterations / 10, 1.0f);  // wake the core up to its clock
  for (int rep = 0; rep < repetitions; ++rep) {
    const auto start = std::chrono::steady_clock::now();
#pragma omp parallel num_threads(threads)
    {
      const int t = omp_get_thread_num();
      sink[t % 64] += chains(iterations, 1.0f + 0.001f * t);
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double flops = 2.0 * 16 * lanes * static_cast<double>(iterations) * threads;
    if (peak.gflops < flops / seconds * 1e-9) {
      peak.gflops = flops / seconds * 1e-9;
      peak.seconds = seconds;
    }
  }
  asm volatile("" : : "r"(sink) : "memory");
  return peak;
}

}  // namespace dfc::perf
