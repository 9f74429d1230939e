// The counter itself must see allocations, or every "no allocation" test would pass vacuously.
#include "tests/support/alloc_counter.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <vector>

#include "common/aligned_buffer.h"

namespace dfc::testing {
namespace {

TEST(AllocCounterTest, CountsNewMallocAndAlignedBuffers) {
  ScopedAllocCounter counter;
  EXPECT_EQ(counter.count(), 0);
  auto p = std::make_unique<int>(3);
  EXPECT_EQ(counter.count(), 1);
  void* volatile raw = std::malloc(100);  // volatile: the compiler may elide a malloc/free pair
  EXPECT_EQ(counter.count(), 2);
  std::free(raw);
  std::vector<float> v(1000);
  EXPECT_EQ(counter.count(), 3);
  AlignedBuffer<float> buffer(1000);
  EXPECT_EQ(counter.count(), 4);
}

TEST(AllocCounterTest, CountsAllocationsOnOtherThreadsOnlyWhileAlive) {
  {
    auto before = std::make_unique<int>(1);  // not counted: no counter alive
  }
  ScopedAllocCounter counter;
  EXPECT_EQ(counter.count(), 0);
#pragma omp parallel num_threads(2)
  { auto p = std::make_unique<double>(1.0); }
  EXPECT_GE(counter.count(), 2);
}

}  // namespace
}  // namespace dfc::testing
