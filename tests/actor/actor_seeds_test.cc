// The actor's seeds keep their values: they decide which episodes every online run played, so a
// change here changes published numbers (actor/actor_seeds.h).
#include "actor/actor_seeds.h"

#include <gtest/gtest.h>

namespace dfc::actor {
namespace {

TEST(ActorSeedsTest, KeepTheirValues) {
  EXPECT_EQ(ActorNoiseSeed(0, 0, 0), 0u);
  EXPECT_EQ(ActorNoiseSeed(3, 2, 1), 3 * 0x9E3779B97F4A7C15ull + 2 * 7919ull + 1);
  EXPECT_EQ(ActorEpisodeSeed(3, 2, 1), 3 * 1000003ull + 2 * 10007ull + 101ull);
  EXPECT_EQ(ActorEvalSeed(42, 5), 42 + 5 * 1000003ull);
  // Distinct per actor and per incarnation.
  EXPECT_NE(ActorNoiseSeed(1, 0, 0), ActorNoiseSeed(1, 1, 0));
  EXPECT_NE(ActorNoiseSeed(1, 0, 0), ActorNoiseSeed(1, 0, 1));
  EXPECT_NE(ActorEpisodeSeed(1, 0, 0), ActorEpisodeSeed(1, 0, 1));
}

}  // namespace
}  // namespace dfc::actor
