// common/plot/cdf.h: the empirical CDF's step corners, ties, clamping and non-finite samples.
#include "common/plot/cdf.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>

namespace dfc::plot {
namespace {

using ::testing::ElementsAre;

TEST(CdfTest, StepsRiseByOneOverNAtEachSortedSample) {
  const StepCurve c = EmpiricalCdf({3, 1, 2, 4}, 0, 5);
  EXPECT_THAT(c.xs, ElementsAre(0, 1, 1, 2, 2, 3, 3, 4, 4, 5));
  EXPECT_THAT(c.ys, ElementsAre(0, 0, 0.25, 0.25, 0.5, 0.5, 0.75, 0.75, 1, 1));
}

TEST(CdfTest, TiedSamplesMakeOneTallerStep) {
  const StepCurve c = EmpiricalCdf({-1, 1, -1, -1}, -2, 2);
  EXPECT_THAT(c.xs, ElementsAre(-2, -1, -1, 1, 1, 2));
  EXPECT_THAT(c.ys, ElementsAre(0, 0, 0.75, 0.75, 1, 1));
}

TEST(CdfTest, SamplesOutsideTheRangeCountAtItsEdgeAndNonFiniteOnesNot) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const StepCurve c = EmpiricalCdf({-10, nan, 0.5, INFINITY}, 0, 1);
  EXPECT_THAT(c.xs, ElementsAre(0, 0, 0, 0.5, 0.5, 1));
  EXPECT_THAT(c.ys, ElementsAre(0, 0, 0.5, 0.5, 1, 1));
  EXPECT_TRUE(EmpiricalCdf({nan}, 0, 1).xs.empty());
  EXPECT_TRUE(EmpiricalCdf({}, 0, 1).ys.empty());
}

}  // namespace
}  // namespace dfc::plot
