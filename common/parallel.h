// MaybeParallelFor, ForEachElementChunk and RunSideBySide: the OpenMP shapes dfc uses outside the
// GEMM.
#pragma once

#include <omp.h>

namespace dfc {

// Calls fn(i) for i in [0, n): over OpenMP threads when parallel is true, else on this thread.
// Why not `#pragma omp parallel if (...)`: libgomp allocates a team for every serialised parallel
// region, which would put heap allocations in the training step's small cases.
// Inside a parallel region (one of RunSideBySide's halves) it runs on the calling thread.
template <typename Fn>
inline void MaybeParallelFor(long n, bool parallel, Fn&& fn) {
  if (parallel && n > 1 && !omp_in_parallel()) {
#pragma omp parallel for schedule(static)
    for (long i = 0; i < n; ++i) fn(i);
  } else {
    for (long i = 0; i < n; ++i) fn(i);
  }
}

// Calls fn(begin, end) over [0, n) in chunks of 16K elements, spread over threads when n is large
// enough to pay for the parallel region (element-wise passes over flat parameter buffers).
template <typename Fn>
inline void ForEachElementChunk(long n, Fn&& fn) {
  constexpr long kChunk = 16384;
  MaybeParallelFor((n + kChunk - 1) / kChunk, n > 4 * kChunk,
                   [&](long c) { fn(c * kChunk, (c + 1) * kChunk < n ? (c + 1) * kChunk : n); });
}

// Runs f and g, which must be independent (no shared writes). With exactly two OpenMP threads they
// run at once, one per thread, and everything inside them (GEMMs, row-block loops, fused
// inference) runs on its own thread; otherwise f then g, each with all threads. Why: on FQL's
// 256-row products two single-threaded halves keep both cores busy without the barrier per packed
// panel a two-thread GEMM meets, and the halves of an agent step are independent (FQL's update,
// docs/readings.md F4: every loss from the pre-update parameters). Results are the same either
// way, since no kernel's result depends on its thread count. g may wait for something f publishes
// (f runs first when they run one after the other), never the reverse: that would deadlock on one
// thread.
template <typename F, typename G>
inline void RunSideBySide(F&& f, G&& g) {
  if (omp_in_parallel() || omp_get_max_threads() != 2) {
    f();
    g();
    return;
  }
#pragma omp parallel num_threads(2)
  {
    if (omp_get_num_threads() < 2) {  // the runtime gave one thread (a thread limit, dynamic teams)
      f();
      g();
    } else if (omp_get_thread_num() == 0) {
      f();
    } else {
      g();
    }
  }
}

}  // namespace dfc
