// Counts heap allocations made by this process while a ScopedAllocCounter is alive.
//
// alloc_counter.cc replaces malloc, calloc, realloc, aligned allocation and every global operator
// new, so allocations from our code, Eigen, the C++ runtime and libgomp are all seen. Counting is
// off unless a ScopedAllocCounter is alive; the counters are atomic, so allocations on OpenMP
// worker threads are counted too. Used by the "no allocation in steady state" tests.
#pragma once

#include <cstdint>

namespace dfc::testing {

// Number of allocation calls since counting was last enabled.
std::int64_t AllocationCount();

class ScopedAllocCounter {
 public:
  ScopedAllocCounter();
  ~ScopedAllocCounter();
  ScopedAllocCounter(const ScopedAllocCounter&) = delete;
  ScopedAllocCounter& operator=(const ScopedAllocCounter&) = delete;
  std::int64_t count() const { return AllocationCount(); }
};

}  // namespace dfc::testing
