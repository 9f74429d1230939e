// Every file writer of the replay (npz, OGBench npz, generic HDF5, D4RL HDF5, snapshots), killed
// between its write and its rename (common/atomic_file.h's test hook, in a forked child): the file
// under the name still holds exactly the old bytes and loads as the old data; a complete write
// afterwards loads as the new data.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <vector>

#include "replay/datasets/hdf5_dataset.h"
#include "replay/datasets/npz_dataset.h"
#include "replay/snapshot.h"
#include "tests/support/dataset_testing.h"
#include "tests/support/kill_before_rename.h"
#include "tests/support/temp_dir.h"

namespace dfc::replay {
namespace {

namespace fs = std::filesystem;

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// `rows` transitions of one episode; `version` shifts every value, so old and new differ
// everywhere.
Dataset Version(int rows, float version) {
  Dataset d;
  d.format = "npz";
  d.obs_dim = 2;
  d.action_dim = 1;
  for (int i = 0; i < rows; ++i) {
    d.observations.insert(d.observations.end(), {version + i, version - i});
    d.next_observations.insert(d.next_observations.end(), {version + i + 1, version - i - 1});
    d.actions.push_back(0.001f * i);
    d.rewards.push_back(version + 0.5f * i);
    d.masks.push_back(1.0f);
    d.terminals.push_back(i + 1 == rows ? 1.0f : 0.0f);
  }
  return d;
}

D4rlArrays AsD4rl(const Dataset& d) {
  D4rlArrays a;
  a.obs_dim = d.obs_dim;
  a.action_dim = d.action_dim;
  a.observations = d.observations;
  a.actions = d.actions;
  a.rewards = d.rewards;
  a.terminals = d.terminals;
  return a;
}

OgbenchEpisodes AsOgbench(const Dataset& d) {
  OgbenchEpisodes e;
  e.obs_dim = d.obs_dim;
  e.action_dim = d.action_dim;
  for (std::int64_t i = 0; i < d.size(); ++i) {
    e.Append(&d.observations[i * d.obs_dim], &d.actions[i * d.action_dim], nullptr, nullptr,
             d.terminals[i] != 0.0f);
  }
  e.rewards = d.rewards;
  e.masks = d.masks;
  return e;
}

struct Writer {
  const char* file;
  std::function<Status(const Dataset&, const std::string&)> write;
  // The rewards the file loads as (each format's own loader).
  std::function<StatusOr<std::vector<float>>(const std::string&)> rewards;
};

StatusOr<std::vector<float>> RewardsOf(StatusOr<Dataset> d) {
  if (!d.ok()) return d.status();
  return d->rewards;
}

std::vector<Writer> Writers() {
  return {
      {"generic.npz", [](const Dataset& d, const std::string& p) { return SaveNpzDataset(d, p); },
       [](const std::string& p) { return RewardsOf(LoadNpzDataset(p, nullptr)); }},
      {"ogbench.npz",
       [](const Dataset& d, const std::string& p) { return SaveOgbenchNpz(p, AsOgbench(d)); },
       // Loaded in OGBench's regular mode: the terminal row goes, the stored rewards of the rest
       // come back.
       [](const std::string& p) { return RewardsOf(LoadNpzDataset(p, nullptr)); }},
      {"generic.hdf5", [](const Dataset& d, const std::string& p) { return SaveHdf5Dataset(d, p); },
       [](const std::string& p) { return RewardsOf(LoadHdf5Dataset(p, nullptr)); }},
      {"d4rl.hdf5",
       [](const Dataset& d, const std::string& p) { return SaveD4rlHdf5(AsD4rl(d), p); },
       [](const std::string& p) { return RewardsOf(LoadHdf5Dataset(p, nullptr)); }},
      {"table.dfcsnap",
       [](const Dataset& d, const std::string& p) { return WriteDatasetSnapshot(d, p); },
       [](const std::string& p) { return RewardsOf(ReadSnapshotAsDataset(p)); }},
  };
}

TEST(InterruptedWriteTest, EveryReplayWriterKilledBeforeRenameLeavesTheOldFile) {
  const Dataset old_data = Version(40, 1.0f), new_data = Version(40, 100.0f);
  for (const Writer& w : Writers()) {
    SCOPED_TRACE(w.file);
    testing::ScopedTempDir dir;
    const std::string path = dir.File(w.file);
    ASSERT_TRUE(w.write(old_data, path).ok());
    const std::string old_bytes = ReadBytes(path);
    StatusOr<std::vector<float>> old_rewards = w.rewards(path);
    ASSERT_TRUE(old_rewards.ok()) << old_rewards.status().message();

    ASSERT_EQ(testing::RunKilledBeforeRename(path, [&] { return w.write(new_data, path); }),
              "killed");
    EXPECT_TRUE(ReadBytes(path) == old_bytes) << "the file under the name changed";
    StatusOr<std::vector<float>> after_kill = w.rewards(path);
    ASSERT_TRUE(after_kill.ok()) << after_kill.status().message();
    EXPECT_EQ(*after_kill, *old_rewards);

    ASSERT_TRUE(w.write(new_data, path).ok());
    StatusOr<std::vector<float>> new_rewards = w.rewards(path);
    ASSERT_TRUE(new_rewards.ok()) << new_rewards.status().message();
    ASSERT_EQ(new_rewards->size(), old_rewards->size());
    for (std::size_t i = 0; i < new_rewards->size(); ++i) {
      EXPECT_NEAR((*new_rewards)[i] - (*old_rewards)[i], 99.0f, 1e-3f) << "row " << i;
    }
  }
}

}  // namespace
}  // namespace dfc::replay
