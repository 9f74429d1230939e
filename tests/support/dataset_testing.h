// ExpectSameColumns: two Datasets hold exactly the same transitions (dims and every column), the
// check every loader / writer round trip ends with.
#pragma once

#include <gtest/gtest.h>

#include "replay/dataset.h"

namespace dfc::testing {

inline void ExpectSameColumns(const replay::Dataset& a, const replay::Dataset& b) {
  EXPECT_EQ(a.obs_dim, b.obs_dim);
  EXPECT_EQ(a.action_dim, b.action_dim);
  EXPECT_EQ(a.qpos_dim, b.qpos_dim);
  EXPECT_EQ(a.qvel_dim, b.qvel_dim);
  EXPECT_EQ(a.observations, b.observations);
  EXPECT_EQ(a.actions, b.actions);
  EXPECT_EQ(a.rewards, b.rewards);
  EXPECT_EQ(a.next_observations, b.next_observations);
  EXPECT_EQ(a.masks, b.masks);
  EXPECT_EQ(a.terminals, b.terminals);
  EXPECT_EQ(a.qpos, b.qpos);
  EXPECT_EQ(a.qvel, b.qvel);
}

}  // namespace dfc::testing
