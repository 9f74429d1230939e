#include "replay/dataset.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "common/columns.h"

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
  // A column this test does not name (one added to the list) gets finite values of its width.
  const ColumnDims dims = d.Dims();
#define DFC_FILL_UNNAMED(name, width) \
  if (d.name.empty()) d.name.assign(3 * dims.width, 0.5f);
  DFC_STORED_COLUMNS(DFC_FILL_UNNAMED)
#undef DFC_FILL_UNNAMED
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

// Validate checks every stored column of the list (common/columns.h), qpos and qvel when their
// dims say the file has them: a short column and a NaN in any one are refused, naming it.
TEST(DatasetTest, ValidateChecksEveryColumnOfTheList) {
  Dataset full;
  full.source = "every.npz";
  full.obs_dim = 2;
  full.action_dim = 3;
  full.qpos_dim = 4;
  full.qvel_dim = 1;
  constexpr std::size_t kRows = 5;
  const ColumnDims dims = full.Dims();
#define DFC_FILL(name, width) full.name.assign(kRows* dims.width, 0.5f);
  DFC_STORED_COLUMNS(DFC_FILL)
#undef DFC_FILL
  ASSERT_TRUE(full.Validate().ok()) << full.Validate().message();
#define DFC_BREAK(name, width)                                                                    \
  {                                                                                               \
    Dataset d = full;                                                                             \
    d.name.pop_back();                                                                            \
    const Status shorter = d.Validate();                                                          \
    EXPECT_FALSE(shorter.ok()) << #name;                                                          \
    /* rows are counted on rewards: a short rewards column shows as the others' excess */         \
    if (std::string(#name) != "rewards") {                                                        \
      EXPECT_NE(shorter.message().find("column '" #name "' has"), std::string::npos) << #name;    \
    }                                                                                             \
    d = full;                                                                                     \
    d.name.back() = std::nanf("");                                                                \
    const Status nan = d.Validate();                                                              \
    EXPECT_NE(nan.message().find("column '" #name "' has a non-finite value"), std::string::npos) \
        << #name << ": " << nan.message();                                                        \
  }
  DFC_STORED_COLUMNS(DFC_BREAK)
#undef DFC_BREAK
  // Without qpos / qvel dims those columns are absent: not checked.
  Dataset no_state = full;
  no_state.qpos_dim = no_state.qvel_dim = 0;
  no_state.qpos.clear();
  no_state.qvel.clear();
  EXPECT_TRUE(no_state.Validate().ok());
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
