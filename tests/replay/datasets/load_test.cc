// LoadDataset / SaveDataset: content-based format detection, exact round trips through every
// output format (convert), env checks, and clear refusals of files that are no dataset at all.
#include "replay/datasets/load.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "common/columns.h"
#include "common/rng.h"
#include "replay/datasets/column_keys.h"
#include "replay/datasets/hdf5_file.h"
#include "replay/datasets/npz.h"
#include "tests/support/dataset_testing.h"
#include "tests/support/temp_dir.h"

namespace dfc::replay {
namespace {

namespace fs = std::filesystem;

Dataset Example(bool with_q) {
  Dataset d;
  d.source = "example";
  d.format = "npz";
  d.obs_dim = 2;
  d.action_dim = 2;
  Rng rng(11);
  for (int i = 0; i < 300; ++i) {
    d.observations.push_back(float(rng.Normal()));
    d.observations.push_back(float(rng.Normal()));
    d.next_observations.push_back(float(rng.Normal()));
    d.next_observations.push_back(float(rng.Normal()));
    d.actions.push_back(float(rng.Uniform(-0.9, 0.9)));
    d.actions.push_back(float(rng.Uniform(-0.9, 0.9)));
    d.rewards.push_back(i % 50 == 49 ? 0.0f : -1.0f);
    d.masks.push_back(i % 50 == 49 ? 0.0f : 1.0f);
    d.terminals.push_back(i % 100 == 99 ? 1.0f : 0.0f);
  }
  if (with_q) {
    d.qpos_dim = 2;
    d.qvel_dim = 2;
    d.qpos = d.observations;
    d.qvel = d.next_observations;
  }
  return d;
}

TEST(LoadDatasetTest, ConvertRoundTripsThroughEveryFormat) {
  const testing::ScopedTempDir tmp;
  const fs::path dir = tmp.path();
  for (bool with_q : {false, true}) {
    const Dataset original = Example(with_q);
    std::string previous = (dir / "start.npz").string();
    ASSERT_TRUE(SaveDataset(original, previous).ok());
    // npz -> hdf5 -> snapshot -> h5 -> npz, comparing after every hop.
    for (const char* next : {"a.hdf5", "b.dfcsnap", "c.h5", "d.npz"}) {
      auto loaded = LoadDataset(previous);
      ASSERT_TRUE(loaded.ok()) << previous << ": " << loaded.status().message();
      testing::ExpectSameColumns(*loaded, original);
      const std::string out = (dir / next).string();
      const Status s = SaveDataset(*loaded, out);
      ASSERT_TRUE(s.ok()) << s.message();
      previous = out;
    }
    auto last = LoadDataset(previous);
    ASSERT_TRUE(last.ok()) << last.status().message();
    testing::ExpectSameColumns(*last, original);
  }
  EXPECT_EQ(LoadDataset((dir / "a.hdf5").string())->format, "hdf5");
  EXPECT_EQ(LoadDataset((dir / "b.dfcsnap").string())->format, "snapshot");
  EXPECT_EQ(LoadDataset((dir / "d.npz").string())->format, "npz");
}

// Every column of DFC_STORED_COLUMNS, filled through the list itself so that a new column is in
// here too: values that differ per column and row (so a writer or reader that drops, swaps or
// leaves out a column fails), actions inside the clip range, the episode flags 0 / 1.
Dataset EveryStoredColumn() {
  Dataset d;
  d.source = "every-column";
  d.obs_dim = 3;
  d.action_dim = 2;
  d.qpos_dim = 4;
  d.qvel_dim = 1;
  const ColumnDims dims = d.Dims();
  const std::size_t n = 7;
#define DFC_FILL_COLUMN(name, width)                                                        \
  for (std::size_t i = 0; i < n * dims.width; ++i) {                                        \
    const ColumnId c = ColumnId::name;                                                      \
    d.name.push_back(c == ColumnId::masks       ? float(i % 2)                              \
                     : c == ColumnId::terminals ? float(i % 3 == 2 || i + 1 == n)           \
                                                : float((Index(c) + 1) * 100 + i) * 1e-4f); \
  }
  DFC_STORED_COLUMNS(DFC_FILL_COLUMN)
#undef DFC_FILL_COLUMN
  return d;
}

// The generic npz and HDF5 layouts store every column of the list under its generic key
// (column_keys.h), nothing else, and read every one back unchanged.
TEST(LoadDatasetTest, GenericFormatsCarryEveryStoredColumn) {
  const testing::ScopedTempDir tmp;
  const Dataset original = EveryStoredColumn();
  ASSERT_TRUE(original.Validate().ok()) << original.Validate().message();
  std::set<std::string> expected_keys;
  for (int c = 0; c < kNumStoredColumns; ++c) {
    expected_keys.insert(ColumnKey(DatasetFormat::kGeneric, static_cast<ColumnId>(c)));
  }
  for (const char* name : {"every.npz", "every.hdf5"}) {
    const std::string path = (fs::path(tmp.path()) / name).string();
    ASSERT_TRUE(SaveDataset(original, path).ok()) << path;
    std::set<std::string> keys;
    if (fs::path(path).extension() == ".npz") {
      auto reader = NpzReader::Open(path);
      ASSERT_TRUE(reader.ok()) << reader.status().message();
      keys.insert(reader->keys().begin(), reader->keys().end());
    } else {
      auto file = Hdf5File::OpenReadOnly(path);
      ASSERT_TRUE(file.ok()) << file.status().message();
      auto entries = file->ListDatasets();
      ASSERT_TRUE(entries.ok()) << entries.status().message();
      for (const Hdf5Entry& e : *entries) keys.insert(e.path);
    }
    EXPECT_EQ(keys, expected_keys) << path;
    auto back = LoadDataset(path);
    ASSERT_TRUE(back.ok()) << path << ": " << back.status().message();
    testing::ExpectSameColumns(*back, original);
  }
}

TEST(LoadDatasetTest, RefusesFilesThatAreNoDatasetWithTheFileInTheMessage) {
  const testing::ScopedTempDir tmp;
  const fs::path dir = tmp.path();
  const std::string empty = (dir / "empty.npz").string();
  std::ofstream(empty).close();
  auto e = LoadDataset(empty);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.status().message().find(empty), std::string::npos);
  EXPECT_NE(e.status().message().find("empty file"), std::string::npos);

  const std::string text = (dir / "notes.hdf5").string();
  std::ofstream(text) << "just some text";
  auto t = LoadDataset(text);
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.status().message().find("not a dataset file"), std::string::npos);

  auto missing = LoadDataset((dir / "nope.npz").string());
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("no such file"), std::string::npos);

  const Status bad_ext = SaveDataset(Example(false), (dir / "out.csv").string());
  ASSERT_FALSE(bad_ext.ok());
  EXPECT_NE(bad_ext.message().find(".npz"), std::string::npos);
}

TEST(LoadDatasetTest, ChecksTheFileAgainstTheNamedEnv) {
  const testing::ScopedTempDir tmp;
  const fs::path dir = tmp.path();
  Dataset d = Example(false);
  d.obs_dim = 1;  // 600 observation values as 600 rows of width 1 would be a different dataset
  d.observations.resize(300);
  d.next_observations.resize(300);
  const std::string path = (dir / "narrow.npz").string();
  ASSERT_TRUE(SaveDataset(d, path).ok());
  auto wrong = LoadDataset(path, "pointmaze-medium-navigate-singletask-task1-v0");
  ASSERT_FALSE(wrong.ok());
  const std::string& m = wrong.status().message();
  EXPECT_NE(m.find(path), std::string::npos);
  EXPECT_NE(m.find("pointmaze-medium-navigate-singletask-task1-v0"), std::string::npos) << m;
  EXPECT_NE(m.find("observations"), std::string::npos) << m;
  EXPECT_NE(m.find("2"), std::string::npos) << m;
  auto unknown = LoadDataset(path, "cartpole-v1");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.status().message().find("unknown env 'cartpole-v1'"), std::string::npos);
}

}  // namespace
}  // namespace dfc::replay
