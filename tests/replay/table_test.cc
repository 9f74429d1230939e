// ReplayTable: FQL's buffer semantics (offline first, FIFO ring after it), uniform seeded sampling
// checked statistically, appends concurrent with sampling, and no allocation in the hot calls.
#include "replay/table.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <thread>
#include <vector>

#include "tests/support/alloc_counter.h"

namespace dfc::replay {
namespace {

// A dataset whose row i has obs (i, 2i), action (i/100), reward i, next obs (i+1, 2i+2).
Dataset Numbered(int rows) {
  Dataset d;
  d.source = "numbered";
  d.format = "npz";
  d.obs_dim = 2;
  d.action_dim = 1;
  for (int i = 0; i < rows; ++i) {
    d.observations.insert(d.observations.end(), {float(i), float(2 * i)});
    d.next_observations.insert(d.next_observations.end(), {float(i + 1), float(2 * i + 2)});
    d.actions.push_back(float(i) / 100.0f);
    d.rewards.push_back(float(i));
    d.masks.push_back(1.0f);
    d.terminals.push_back(i == rows - 1 ? 1.0f : 0.0f);
  }
  return d;
}

void AppendNumbered(ReplayTable& table, int i) {
  const float obs[2] = {float(i), float(2 * i)}, next[2] = {float(i + 1), float(2 * i + 2)};
  const float action = float(i) / 100.0f;
  table.Append({obs, &action, float(i), next, 1.0f, 0.0f});
}

TEST(ReplayTableTest, OfflineDataThenFifoRingOverTheWholeCapacity) {
  ReplayTable table({.obs_dim = 2, .action_dim = 1, .capacity = 5});
  ASSERT_TRUE(table.LoadOffline(Numbered(3)).ok());
  EXPECT_EQ(table.size(), 3);
  EXPECT_EQ(table.write_cursor(), 3);  // FQL: the pointer starts after the dataset
  AppendNumbered(table, 100);
  AppendNumbered(table, 101);
  EXPECT_EQ(table.size(), 5);
  EXPECT_EQ(table.write_cursor(), 0);
  AppendNumbered(table, 102);  // full: overwrites the oldest row, offline row 0
  EXPECT_EQ(table.size(), 5);
  const float* rewards = table.UnsafeColumnData(Index(ColumnId::rewards));
  EXPECT_EQ(rewards[0], 102.0f);
  EXPECT_EQ(rewards[1], 1.0f);  // offline rows 1, 2 still there
  EXPECT_EQ(rewards[2], 2.0f);
  EXPECT_EQ(rewards[3], 100.0f);
  EXPECT_EQ(table.total_appended(), 3);
  EXPECT_EQ(table.offline_rows(), 3);
}

// The table's columns are common/columns.h's, in its order, then qpos and qvel: the enumerators
// that code names must be the columns the list puts at those indices.
TEST(ReplayTableTest, ColumnsFollowTheColumnList) {
  EXPECT_STREQ(ReplayTable::ColumnName(Index(ColumnId::observations)), "observations");
  EXPECT_STREQ(ReplayTable::ColumnName(Index(ColumnId::actions)), "actions");
  EXPECT_STREQ(ReplayTable::ColumnName(Index(ColumnId::rewards)), "rewards");
  EXPECT_STREQ(ReplayTable::ColumnName(Index(ColumnId::next_observations)), "next_observations");
  EXPECT_STREQ(ReplayTable::ColumnName(Index(ColumnId::masks)), "masks");
  EXPECT_STREQ(ReplayTable::ColumnName(Index(ColumnId::terminals)), "terminals");
  EXPECT_STREQ(ReplayTable::ColumnName(Index(ColumnId::qpos)), "qpos");
  EXPECT_STREQ(ReplayTable::ColumnName(Index(ColumnId::qvel)), "qvel");
  ReplayTable table({.obs_dim = 3, .action_dim = 2, .qpos_dim = 4, .capacity = 5});
  int c = 0;
  const ColumnDims dims{.obs = 3, .action = 2};
#define DFC_WIDTH(name, width) \
  EXPECT_EQ(table.ColumnWidth(c++), static_cast<int>(dims.width)) << #name;
  DFC_TRANSITION_COLUMNS(DFC_WIDTH)
#undef DFC_WIDTH
  EXPECT_EQ(table.ColumnWidth(Index(ColumnId::qpos)), 4);
  EXPECT_EQ(table.ColumnWidth(Index(ColumnId::qvel)), 0);
}

// Every transition column of the list goes through Append and comes back from Sample: row i
// holds 1000 c + 10 i + k in value k of column c (c its index in the list), so a column copied
// from another, a row from another, or a value from another, all show.
TEST(ReplayTableTest, EveryColumnOfTheListRoundTripsThroughAppendAndSample) {
  constexpr int kObs = 3, kAct = 2, kRows = 4;
  const ColumnDims dims{.obs = kObs, .action = kAct};
  ReplayTable table({.obs_dim = kObs, .action_dim = kAct, .capacity = kRows});
  auto value = [](int column, int row, std::size_t k) {
    return 1000.0f * column + 10.0f * row + static_cast<float>(k);
  };
  for (int i = 0; i < kRows; ++i) {
    std::vector<std::vector<float>> values;  // keeps each column's row alive for the view
    TransitionView row;
#define DFC_ROW(name, width)                                          \
  {                                                                   \
    const int c = Index(ColumnId::name);                              \
    std::vector<float>& v = values.emplace_back(dims.width);          \
    for (std::size_t k = 0; k < v.size(); ++k) v[k] = value(c, i, k); \
    TakeRow(row.name, v.data(), 0, v.size());                         \
  }
    values.reserve(kNumTransitionColumns);
    DFC_TRANSITION_COLUMNS(DFC_ROW)
#undef DFC_ROW
    table.Append(row);
  }
  Batch batch = table.MakeBatch(64);
  Rng rng(3);
  table.Sample(rng, batch);
  for (int r = 0; r < batch.rows; ++r) {
    // The sampled row's index, read from the rewards (1000 c + 10 i).
    const int i = static_cast<int>(
        std::lround((batch.rewards[r] - 1000.0f * Index(ColumnId::rewards)) / 10.0f));
    ASSERT_TRUE(i >= 0 && i < kRows) << batch.rewards[r];
#define DFC_CHECK_ROW(name, width)                                      \
  for (std::size_t k = 0; k < dims.width; ++k) {                        \
    EXPECT_EQ(batch.name[static_cast<std::size_t>(r) * dims.width + k], \
              value(Index(ColumnId::name), i, k))                       \
        << #name << " row " << i << " value " << k;                     \
  }
    DFC_TRANSITION_COLUMNS(DFC_CHECK_ROW)
#undef DFC_CHECK_ROW
  }
}

TEST(ReplayTableTest, RefusesDatasetsThatDoNotFit) {
  ReplayTable table({.obs_dim = 2, .action_dim = 1, .capacity = 5});
  const Status too_big = table.LoadOffline(Numbered(6));
  ASSERT_FALSE(too_big.ok());
  EXPECT_NE(too_big.message().find("capacity"), std::string::npos);
  ReplayTable other({.obs_dim = 3, .action_dim = 1, .capacity = 50});
  const Status dims = other.LoadOffline(Numbered(6));
  ASSERT_FALSE(dims.ok());
  EXPECT_NE(dims.message().find("obs 2"), std::string::npos);
}

TEST(ReplayTableTest, SamplesUniformlyAndReproduciblyForASeed) {
  constexpr int kRows = 20, kBatch = 256, kBatches = 400;  // 102,400 draws
  ReplayTable table({.obs_dim = 2, .action_dim = 1, .capacity = 64});
  ASSERT_TRUE(table.LoadOffline(Numbered(kRows)).ok());
  Batch batch = table.MakeBatch(kBatch);
  std::vector<int> counts(kRows, 0);
  Rng rng(7);
  for (int b = 0; b < kBatches; ++b) {
    table.Sample(rng, batch);
    for (int i = 0; i < kBatch; ++i) {
      const int row = static_cast<int>(batch.rewards[i]);
      ASSERT_GE(row, 0);
      ASSERT_LT(row, kRows);
      // Columns of one sample come from the same row.
      ASSERT_EQ(batch.observations[2 * i], float(row));
      ASSERT_EQ(batch.next_observations[2 * i + 1], float(2 * row + 2));
      ASSERT_EQ(batch.actions[i], float(row) / 100.0f);
      ++counts[row];
    }
  }
  // Chi-square goodness of fit, 19 degrees of freedom: P(chi2 > 43.8) = 0.001.
  const double expected = double(kBatch) * kBatches / kRows;
  double chi2 = 0;
  for (int c : counts) chi2 += (c - expected) * (c - expected) / expected;
  EXPECT_LT(chi2, 43.8);
  // Same seed, same batch; another seed, another batch.
  Batch a = table.MakeBatch(64), b = table.MakeBatch(64), c = table.MakeBatch(64);
  Rng r1(99), r2(99), r3(100);
  table.Sample(r1, a);
  table.Sample(r2, b);
  table.Sample(r3, c);
  EXPECT_TRUE(std::equal(a.rewards.data(), a.rewards.data() + 64, b.rewards.data()));
  EXPECT_FALSE(std::equal(a.rewards.data(), a.rewards.data() + 64, c.rewards.data()));
}

TEST(ReplayTableTest, AppendsFromOneThreadWhileAnotherSamplesNeverTearRows) {
  ReplayTable table({.obs_dim = 2, .action_dim = 1, .capacity = 1000});
  ASSERT_TRUE(table.LoadOffline(Numbered(10)).ok());
  std::atomic<bool> done{false};
  std::atomic<long> sampled{0};  // batches the reader has taken
  std::thread writer([&] {
    for (int i = 10; i < 200000; ++i) {
      AppendNumbered(table, i);
      // Every 1000 rows, wait for the reader's next batch: the two really overlap however the
      // threads are scheduled (one core, a loaded machine), about 200 batches during the writes.
      if (i % 1000 == 0) {
        const long seen = sampled.load();
        while (sampled.load() == seen) std::this_thread::yield();
      }
    }
    done = true;
  });
  Batch batch = table.MakeBatch(256);
  Rng rng(3);
  long checked = 0;
  while (!done.load()) {
    table.Sample(rng, batch);
    sampled.fetch_add(1);
    for (int i = 0; i < 256; ++i) {
      const float r = batch.rewards[i];
      ASSERT_EQ(batch.observations[2 * i], r);
      ASSERT_EQ(batch.observations[2 * i + 1], 2 * r);
      ASSERT_EQ(batch.next_observations[2 * i], r + 1);
      ++checked;
    }
  }
  writer.join();
  EXPECT_GE(checked, 199L * 256);
  EXPECT_EQ(table.size(), 1000);
  EXPECT_EQ(table.total_appended(), 200000 - 10);
}

TEST(ReplayTableTest, AppendAndSampleDoNotAllocate) {
  ReplayTable table({.obs_dim = 2, .action_dim = 1, .capacity = 100});
  ASSERT_TRUE(table.LoadOffline(Numbered(10)).ok());
  Batch batch = table.MakeBatch(256);
  Rng rng(1);
  testing::ScopedAllocCounter counter;
  for (int i = 0; i < 500; ++i) {
    AppendNumbered(table, i);
    table.Sample(rng, batch);
  }
  EXPECT_EQ(counter.count(), 0);
}

}  // namespace
}  // namespace dfc::replay
