#include "replay/dataset_stats.h"

#include <gtest/gtest.h>

namespace dfc::replay {
namespace {

TEST(DatasetStatsTest, ReturnsLengthsAndSuccessPerEpisode) {
  Dataset d;
  d.obs_dim = 1;
  d.action_dim = 1;
  // Episode 1: 3 steps, rewards -1 -1 0, mask 0 at the goal. Episode 2: 2 steps, never succeeds.
  d.rewards = {-1, -1, 0, -1, -1};
  d.masks = {1, 1, 0, 1, 1};
  d.terminals = {0, 0, 1, 0, 1};
  d.actions = {0.5f, -0.9f, 0, 0, 0};
  d.observations = d.next_observations = {0, 0, 0, 0, 0};
  const DatasetStats s = ComputeStats(d);
  EXPECT_EQ(s.transitions, 5);
  EXPECT_EQ(s.episodes, 2);
  EXPECT_DOUBLE_EQ(s.episode_return.mean, -2.0);  // (-2 + -2) / 2
  EXPECT_DOUBLE_EQ(s.episode_length.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.episode_length.max, 3.0);
  EXPECT_DOUBLE_EQ(s.success_fraction, 0.5);
  EXPECT_DOUBLE_EQ(s.mask_mean, 0.8);
  EXPECT_DOUBLE_EQ(s.reward.min, -1.0);
  EXPECT_DOUBLE_EQ(s.reward.max, 0.0);
  EXPECT_NEAR(s.action_abs_max, 0.9, 1e-7);
}

}  // namespace
}  // namespace dfc::replay
