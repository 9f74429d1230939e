#include "replay/dataset.h"

#include <gtest/gtest.h>

#include <cmath>

namespace dfc::replay {
namespace {

Dataset Tiny() {
  Dataset d;
  d.source = "tiny.npz";
  d.obs_dim = 2;
  d.action_dim = 1;
  d.observations = {0, 0, 1, 1, 2, 2};
  d.next_observations = {1, 1, 2, 2, 3, 3};
  d.actions = {0.5f, -2.0f, 1.0f};
  d.rewards = {0, 0, 1};
  d.masks = {1, 1, 0};
  d.terminals = {0, 1, 0};
  return d;
}

TEST(DatasetTest, CountsEpisodesIncludingAnUnfinishedLastOne) {
  Dataset d = Tiny();
  EXPECT_EQ(d.size(), 3);
  EXPECT_EQ(d.episodes(), 2);  // one ended at row 1, one cut after row 2
  d.terminals = {0, 1, 1};
  EXPECT_EQ(d.episodes(), 2);
}

TEST(DatasetTest, ValidateNamesTheColumnAndRow) {
  Dataset d = Tiny();
  EXPECT_TRUE(d.Validate().ok());
  d.next_observations[3] = std::nanf("");
  Status s = d.Validate();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("tiny.npz"), std::string::npos);
  EXPECT_NE(s.message().find("next_observations"), std::string::npos);
  EXPECT_NE(s.message().find("row 1"), std::string::npos);
  d = Tiny();
  d.actions.pop_back();
  s = d.Validate();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("'actions' has 2 values, expected 3 rows x 1"), std::string::npos);
}

TEST(DatasetTest, ClipActionsToFqlBound) {
  Dataset d = Tiny();
  d.ClipActions();
  EXPECT_EQ(d.actions[0], 0.5f);
  EXPECT_EQ(d.actions[1], -kActionClip);
  EXPECT_EQ(d.actions[2], kActionClip);
  EXPECT_LT(kActionClip, 1.0f);
}

}  // namespace
}  // namespace dfc::replay
