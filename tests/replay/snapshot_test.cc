// Snapshots: exact round trips of a wrapped ring table (with its rate-limiter counters) and of a
// dataset, atomic replacement, and refusal of corrupt, truncated and mismatched files.
#include "replay/snapshot.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tests/support/dataset_testing.h"
#include "tests/support/temp_dir.h"

namespace dfc::replay {
namespace {

namespace fs = std::filesystem;

Dataset Sample(int rows, bool with_q) {
  Dataset d;
  d.source = "sample.npz";
  d.format = "npz";
  d.obs_dim = 3;
  d.action_dim = 2;
  Rng rng(5);
  for (int i = 0; i < rows; ++i) {
    for (int k = 0; k < 3; ++k) {
      d.observations.push_back(float(rng.Normal()));
      d.next_observations.push_back(float(rng.Normal()));
    }
    d.actions.push_back(float(rng.Uniform(-1, 1)));
    d.actions.push_back(float(rng.Uniform(-1, 1)));
    d.rewards.push_back(float(i));
    d.masks.push_back(i % 7 == 0 ? 0.0f : 1.0f);
    d.terminals.push_back(i % 10 == 9 ? 1.0f : 0.0f);
  }
  if (with_q) {
    d.qpos_dim = 2;
    d.qvel_dim = 1;
    for (int i = 0; i < rows; ++i) {
      d.qpos.insert(d.qpos.end(), {float(i), float(-i)});
      d.qvel.push_back(float(i) * 0.5f);
    }
  }
  // Columns this test does not know by name (a column added to the list) get their own values,
  // so that every round trip below covers them too.
  const ColumnDims dims = d.Dims();
#define DFC_FILL_UNNAMED(name, width)                                               \
  if (d.name.empty()) {                                                             \
    for (std::size_t i = 0; i < static_cast<std::size_t>(rows) * dims.width; ++i) { \
      d.name.push_back(0.25f * float(i));                                           \
    }                                                                               \
  }
  DFC_STORED_COLUMNS(DFC_FILL_UNNAMED)
#undef DFC_FILL_UNNAMED
  return d;
}

TEST(SnapshotTest, TableRoundTripKeepsRingBookkeepingAndLimiterCounters) {
  const testing::ScopedTempDir tmp;
  const fs::path dir = tmp.path();
  TableSpec spec{.obs_dim = 3, .action_dim = 2, .qpos_dim = 2, .qvel_dim = 1, .capacity = 50};
  ReplayTable table(spec);
  ASSERT_TRUE(table.LoadOffline(Sample(40, true)).ok());
  const float obs[3] = {9, 9, 9}, act[2] = {0.5f, -0.5f}, q[2] = {1, 2}, v[1] = {3};
  for (int i = 0; i < 23; ++i) {  // wraps
    table.Append({.observations = obs,
                  .actions = act,
                  .rewards = 1000.0f + i,
                  .next_observations = obs,
                  .masks = 1,
                  .qpos = q,
                  .qvel = v});
  }
  RateLimiter limiter(*RateLimiterOptions::SampleToInsertRatio(4.0, 10, 20.0));
  limiter.Insert(63);
  limiter.Sample(200);
  const std::string path = (dir / "replay.dfcsnap").string();
  ASSERT_TRUE(WriteTableSnapshot(table, path, &limiter, "unit test").ok());
  EXPECT_FALSE(fs::exists(path + ".tmp." + std::to_string(::getpid())));

  ReplayTable restored(spec);
  RateLimiter::State state;
  const Status s = ReadTableSnapshot(path, restored, &state);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(restored.size(), 50);
  EXPECT_EQ(restored.write_cursor(), table.write_cursor());
  EXPECT_EQ(restored.total_appended(), 23);
  EXPECT_EQ(restored.offline_rows(), 40);
  EXPECT_EQ(state.inserts, 63);
  EXPECT_EQ(state.samples, 200);
  for (int c = 0; c < ReplayTable::kNumColumns; ++c) {
    const std::size_t n = 50 * table.ColumnWidth(c);
    EXPECT_TRUE(std::equal(table.UnsafeColumnData(c), table.UnsafeColumnData(c) + n,
                           restored.UnsafeColumnData(c)))
        << ReplayTable::ColumnName(c);
  }
  // The same file as a dataset: the wrapped ring comes back in time order (oldest first).
  auto as_dataset = ReadSnapshotAsDataset(path);
  ASSERT_TRUE(as_dataset.ok()) << as_dataset.status().message();
  EXPECT_EQ(as_dataset->size(), 50);
  // 10 appends filled slots 40-49, 13 more overwrote offline rows 0-12: the oldest is row 13.
  EXPECT_EQ(as_dataset->rewards.front(), 13.0f);
  EXPECT_EQ(as_dataset->rewards.back(), 1022.0f);
}

// The columns' order in a file is part of the format (files written before stay readable, and
// tools may read them in order): common/columns.h's order, which must stay this one.
TEST(SnapshotTest, FilesListTheColumnsInTheFormatsOrder) {
  const testing::ScopedTempDir tmp;
  const std::string path = (fs::path(tmp.path()) / "order.dfcsnap").string();
  ASSERT_TRUE(WriteDatasetSnapshot(Sample(8, true), path).ok());
  auto header = ReadSnapshotHeader(path);
  ASSERT_TRUE(header.ok()) << header.status().message();
  std::vector<std::string> names;
  for (const auto& c : header->columns()) names.push_back(c.name());
  const std::vector<std::string> expected = {"observations",      "actions", "rewards",
                                             "next_observations", "masks",
#ifdef DFC_TEST_EXTRA_COLUMN
                                             "test_extra",
#endif
                                             "terminals",         "qpos",    "qvel"};
  EXPECT_EQ(names, expected);
  // A table snapshot lists them in the same order.
  ReplayTable table({.obs_dim = 3, .action_dim = 2, .qpos_dim = 2, .qvel_dim = 1, .capacity = 8});
  ASSERT_TRUE(table.LoadOffline(Sample(8, true)).ok());
  ASSERT_TRUE(WriteTableSnapshot(table, path, nullptr, "order").ok());
  header = ReadSnapshotHeader(path);
  ASSERT_TRUE(header.ok());
  names.clear();
  for (const auto& c : header->columns()) names.push_back(c.name());
  EXPECT_EQ(names, expected);
}

TEST(SnapshotTest, DatasetRoundTripIsExactAndReplacesAtomically) {
  const testing::ScopedTempDir tmp;
  const fs::path dir = tmp.path();
  const std::string path = (dir / "data.dfcsnap").string();
  const Dataset first = Sample(100, false), second = Sample(37, true);
  ASSERT_TRUE(WriteDatasetSnapshot(first, path).ok());
  ASSERT_TRUE(WriteDatasetSnapshot(second, path).ok());  // replaces the first
  auto back = ReadSnapshotAsDataset(path);
  ASSERT_TRUE(back.ok()) << back.status().message();
  testing::ExpectSameColumns(*back, second);
  EXPECT_EQ(back->format, "snapshot");
  auto header = ReadSnapshotHeader(path);
  ASSERT_TRUE(header.ok());
  EXPECT_EQ(header->rows(), 37);
  EXPECT_EQ(header->source(), "sample.npz");
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) files += entry.is_regular_file();
  EXPECT_EQ(files, 1);  // no temp file left behind
}

TEST(SnapshotTest, RefusesCorruptTruncatedForeignAndMismatchedFiles) {
  const testing::ScopedTempDir tmp;
  const fs::path dir = tmp.path();
  const std::string path = (dir / "data.dfcsnap").string();
  ASSERT_TRUE(WriteDatasetSnapshot(Sample(64, false), path).ok());
  const auto size = fs::file_size(path);

  {  // flip one byte inside the terminals column's data (the header says where it lies)
    auto header = ReadSnapshotHeader(path);
    ASSERT_TRUE(header.ok());
    std::uint64_t at = 0;
    for (const auto& c : header->columns()) {
      if (c.name() == "terminals") at = c.offset() + c.bytes() - 3;
    }
    ASSERT_GT(at, 0u);
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(at));
    f.put('\x55');
  }
  auto flipped = ReadSnapshotAsDataset(path);
  ASSERT_FALSE(flipped.ok());
  EXPECT_NE(flipped.status().message().find("CRC32"), std::string::npos);
  EXPECT_NE(flipped.status().message().find("terminals"), std::string::npos);
  EXPECT_NE(flipped.status().message().find(path), std::string::npos);

  ASSERT_TRUE(WriteDatasetSnapshot(Sample(64, false), path).ok());
  fs::resize_file(path, size - 5000);  // cuts into the last column (files end block-aligned)
  auto truncated = ReadSnapshotAsDataset(path);
  ASSERT_FALSE(truncated.ok());
  EXPECT_NE(truncated.status().message().find("truncated"), std::string::npos);

  const std::string foreign = (dir / "foreign.bin").string();
  std::ofstream(foreign) << "PK\x03\x04 this is not a snapshot";
  auto not_snapshot = ReadSnapshotAsDataset(foreign);
  ASSERT_FALSE(not_snapshot.ok());
  EXPECT_NE(not_snapshot.status().message().find("not a dfc snapshot"), std::string::npos);

  ASSERT_TRUE(WriteDatasetSnapshot(Sample(64, false), path).ok());
  ReplayTable wrong({.obs_dim = 4, .action_dim = 2, .capacity = 100});
  const Status dims = ReadTableSnapshot(path, wrong, nullptr);
  ASSERT_FALSE(dims.ok());
  EXPECT_NE(dims.message().find("do not match"), std::string::npos);
  ReplayTable small({.obs_dim = 3, .action_dim = 2, .capacity = 10});
  EXPECT_FALSE(ReadTableSnapshot(path, small, nullptr).ok());

  const Status no_dir = WriteDatasetSnapshot(Sample(4, false), (dir / "missing" / "x").string());
  ASSERT_FALSE(no_dir.ok());
  EXPECT_NE(no_dir.message().find("cannot create"), std::string::npos);
}

}  // namespace
}  // namespace dfc::replay
