// MaybeParallelFor and ForEachElementChunk: the OpenMP loop shapes dfc uses outside the GEMM.
#pragma once

namespace dfc {

// Calls fn(i) for i in [0, n): over OpenMP threads when parallel is true, else on this thread.
// Why not `#pragma omp parallel if (...)`: libgomp allocates a team for every serialised parallel
// region, which would put heap allocations in the training step's small cases.
template <typename Fn>
inline void MaybeParallelFor(long n, bool parallel, Fn&& fn) {
  if (parallel && n > 1) {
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

}  // namespace dfc
