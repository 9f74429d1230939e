// MaybeParallelFor: the one OpenMP loop shape dfc uses outside the GEMM.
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

}  // namespace dfc
