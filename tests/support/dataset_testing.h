// ExpectSameColumns: two Datasets hold exactly the same transitions (dims and every column of
// common/columns.h's DFC_STORED_COLUMNS), the check every loader / writer round trip ends with.
#pragma once

#include <gtest/gtest.h>

#include "common/columns.h"
#include "replay/dataset.h"

namespace dfc::testing {

inline void ExpectSameColumns(const replay::Dataset& a, const replay::Dataset& b) {
  EXPECT_EQ(a.obs_dim, b.obs_dim);
  EXPECT_EQ(a.action_dim, b.action_dim);
  EXPECT_EQ(a.qpos_dim, b.qpos_dim);
  EXPECT_EQ(a.qvel_dim, b.qvel_dim);
#define DFC_EXPECT_SAME_COLUMN(name, width) EXPECT_EQ(a.name, b.name) << #name;
  DFC_STORED_COLUMNS(DFC_EXPECT_SAME_COLUMN)
#undef DFC_EXPECT_SAME_COLUMN
}

}  // namespace dfc::testing
