// The timing both peak probes share (fma_peak.cc, bf16_peak.cc): one warm-up call (the core
// climbs to its clock), then `repetitions` timed rounds, each calling run(iterations, seed) once
// on every one of `threads` OpenMP threads (a seed of its own per thread), the best round kept: a
// peak is a maximum, not a typical value. flops_per_call is one call's FLOPs on one thread.
// Stateless; call it from outside a parallel region.
#pragma once

#include <omp.h>

#include <chrono>

namespace dfc::perf {

struct PeakTiming {
  double gflops = 0;
  double seconds = 0;  // the best round's wall time
};

template <class Run>
PeakTiming BestChainRate(int threads, int repetitions, long iterations, double flops_per_call,
                         Run run) {
  PeakTiming best;
  float sink[64] = {};         // results kept so the chains are not optimised away
  run(iterations / 10, 1.0f);  // wake the core up to its clock
  for (int rep = 0; rep < repetitions; ++rep) {
    const auto start = std::chrono::steady_clock::now();
#pragma omp parallel num_threads(threads)
    {
      const int t = omp_get_thread_num();
      sink[t % 64] += run(iterations, 1.0f + 0.001f * t);
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double gflops = flops_per_call * threads / seconds * 1e-9;
    if (best.gflops < gflops) best = {gflops, seconds};
  }
  asm volatile("" : : "r"(sink) : "memory");
  return best;
}

}  // namespace dfc::perf
