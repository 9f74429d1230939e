#include "replay/datasets/npz_dataset.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "replay/datasets/npz.h"
#include "tests/replay/datasets/npz_fixtures.h"
#include "tests/support/dataset_testing.h"

namespace dfc::replay {
namespace {

using testing::ErrorMentions;
using testing::ReadBytes;
using testing::ScopedTempDir;
using testing::WriteBytes;
using testing::WriteZipMembers;

constexpr int kEpisodes = 3;
constexpr int kSteps = 5;  // stored steps per episode -> 4 transitions each

// The xy of stored step `t` of episode `e`. Near pointmaze-medium task1's goal (20, 20), whose
// threshold is 1.0: episode 1 steps 2 (distance 0.707) and 3 (exactly 1.0) succeed, episode 2
// step 1 (distance 1.5) does not, and episode 1's last stored step sits on the goal but is dropped.
std::array<float, 2> Xy(int e, int t) {
  if (e == 1 && t == 2) return {20.5f, 20.5f};
  if (e == 1 && t == 3) return {21.0f, 20.0f};
  if (e == 1 && t == 4) return {20.0f, 20.0f};
  if (e == 2 && t == 1) return {21.5f, 20.0f};
  return {static_cast<float>(e * 100 + t), static_cast<float>(-t)};
}

// Three pointmaze episodes of five stored steps: obs = qpos = xy, qvel = (e, t), actions in the
// unclipped range [-1, 1] plus one at exactly 1.
OgbenchEpisodes PointmazeEpisodes() {
  OgbenchEpisodes raw;
  raw.obs_dim = 2;
  raw.action_dim = 2;
  raw.qpos_dim = 2;
  raw.qvel_dim = 2;
  for (int e = 0; e < kEpisodes; ++e) {
    for (int t = 0; t < kSteps; ++t) {
      const std::array<float, 2> xy = Xy(e, t);
      const float action[2] = {t == 0 ? 1.0f : 0.1f * t, -0.5f};
      const float qvel[2] = {static_cast<float>(e), static_cast<float>(t)};
      raw.Append(xy.data(), action, xy.data(), qvel, t == kSteps - 1);
    }
  }
  return raw;
}

tasks::TaskInfo Task(const std::string& name) {
  StatusOr<tasks::TaskInfo> task = tasks::FindTask(name);
  EXPECT_TRUE(task.ok()) << task.status().message();
  return *task;
}

// Checks the regular-mode load of PointmazeEpisodes() relabelled for pointmaze-medium task1.
void ExpectPointmazeTask1(const Dataset& d, const std::string& path) {
  constexpr int kTransitions = kEpisodes * (kSteps - 1);
  EXPECT_EQ(d.source, path);
  EXPECT_EQ(d.format, "ogbench_npz");
  ASSERT_EQ(d.size(), kTransitions);
  EXPECT_EQ(d.obs_dim, 2);
  EXPECT_EQ(d.action_dim, 2);
  EXPECT_EQ(d.qpos_dim, 2);
  EXPECT_EQ(d.qvel_dim, 2);
  EXPECT_EQ(d.episodes(), kEpisodes);
  for (int e = 0; e < kEpisodes; ++e) {
    for (int t = 0; t + 1 < kSteps; ++t) {
      const int i = e * (kSteps - 1) + t;
      SCOPED_TRACE("episode " + std::to_string(e) + " step " + std::to_string(t));
      EXPECT_EQ(d.observations[2 * i], Xy(e, t)[0]);
      EXPECT_EQ(d.observations[2 * i + 1], Xy(e, t)[1]);
      // The successor is the following stored row, also across the last transition.
      EXPECT_EQ(d.next_observations[2 * i], Xy(e, t + 1)[0]);
      EXPECT_EQ(d.next_observations[2 * i + 1], Xy(e, t + 1)[1]);
      EXPECT_EQ(d.qpos[2 * i], Xy(e, t)[0]);
      EXPECT_EQ(d.qvel[2 * i], e);
      EXPECT_EQ(d.qvel[2 * i + 1], t);
      EXPECT_EQ(d.terminals[i], t == kSteps - 2 ? 1.0f : 0.0f);
      const bool success = e == 1 && (t == 2 || t == 3);
      EXPECT_EQ(d.rewards[i], success ? 0.0f : -1.0f);
      EXPECT_EQ(d.masks[i], success ? 0.0f : 1.0f);
      EXPECT_EQ(d.actions[2 * i], t == 0 ? kActionClip : 0.1f * t);  // 1.0 is clipped
    }
  }
}

TEST(NpzDatasetTest, OgbenchRegularModeWithSingletaskRelabelling) {
  const ScopedTempDir tmp;
  const std::string path = tmp.path() + "/episodes.npz";
  ASSERT_TRUE(SaveOgbenchNpz(path, PointmazeEpisodes()).ok());
  const tasks::TaskInfo task = Task("pointmaze-medium-navigate-singletask-task1-v0");
  StatusOr<Dataset> d = LoadNpzDataset(path, &task);
  ASSERT_TRUE(d.ok()) << d.status().message();
  ExpectPointmazeTask1(*d, path);
}

TEST(NpzDatasetTest, OgbenchFileIsStoredAsNumpyWouldWriteIt) {
  const ScopedTempDir tmp;
  const std::string path = tmp.path() + "/raw.npz";
  ASSERT_TRUE(SaveOgbenchNpz(path, PointmazeEpisodes()).ok());
  StatusOr<NpzReader> reader = NpzReader::Open(path);
  ASSERT_TRUE(reader.ok());
  EXPECT_EQ(reader->keys(),
            (std::vector<std::string>{"observations", "actions", "terminals", "qpos", "qvel"}));
  StatusOr<NpyArray> terminals = reader->Read("terminals");
  ASSERT_TRUE(terminals.ok());
  EXPECT_EQ(terminals->dtype, "|b1");
  EXPECT_EQ(terminals->shape, (std::vector<std::int64_t>{kEpisodes * kSteps}));
  StatusOr<NpyArray> obs = reader->Read("observations");
  ASSERT_TRUE(obs.ok());
  EXPECT_EQ(obs->dtype, "<f4");
  EXPECT_EQ(obs->shape, (std::vector<std::int64_t>{kEpisodes * kSteps, 2}));
}

TEST(NpzDatasetTest, InfersTheTaskFromOgbenchFileNames) {
  const ScopedTempDir tmp;
  const std::string dir = tmp.path();
  for (const std::string name :
       {"pointmaze-medium-navigate-v0.npz", "pointmaze-medium-navigate-v0-val.npz",
        "pointmaze-medium-navigate-singletask-task1-v0.npz"}) {
    const std::string path = dir + "/" + name;
    ASSERT_TRUE(SaveOgbenchNpz(path, PointmazeEpisodes()).ok());
    StatusOr<Dataset> d = LoadNpzDataset(path, nullptr);
    ASSERT_TRUE(d.ok()) << name << ": " << d.status().message();
    ExpectPointmazeTask1(*d, path);
  }
  // Another task's goal gives other labels: task2's goal is far from (20, 20).
  const std::string other = dir + "/pointmaze-medium-navigate-singletask-task2-v0.npz";
  ASSERT_TRUE(SaveOgbenchNpz(other, PointmazeEpisodes()).ok());
  StatusOr<Dataset> d = LoadNpzDataset(other, nullptr);
  ASSERT_TRUE(d.ok()) << d.status().message();
  for (float r : d->rewards) EXPECT_EQ(r, -1.0f);
}

TEST(NpzDatasetTest, OgbenchWithoutATaskAsksForTheEnv) {
  const ScopedTempDir tmp;
  const std::string path = tmp.path() + "/my_collection.npz";
  ASSERT_TRUE(SaveOgbenchNpz(path, PointmazeEpisodes()).ok());
  EXPECT_TRUE(ErrorMentions(LoadNpzDataset(path, nullptr).status(), {path, "'rewards'", "--env"}));
}

// dfc's own files store their env (`dfc_env`), so a file of any name loads without --env; the
// caller's task and the file name still come first.
TEST(NpzDatasetTest, OgbenchFileThatStoresItsEnvNeedsNoTask) {
  const ScopedTempDir tmp;
  const std::string path = tmp.path() + "/foo.npz";
  OgbenchEpisodes raw = PointmazeEpisodes();
  raw.env = "pointmaze-medium-navigate-singletask-task1-v0";
  ASSERT_TRUE(SaveOgbenchNpz(path, raw).ok());
  StatusOr<Dataset> d = LoadNpzDataset(path, nullptr);
  ASSERT_TRUE(d.ok()) << d.status().message();
  const tasks::TaskInfo task = Task("pointmaze-medium-navigate-singletask-task1-v0");
  StatusOr<Dataset> given = LoadNpzDataset(path, &task);
  ASSERT_TRUE(given.ok()) << given.status().message();
  EXPECT_EQ(d->rewards, given->rewards);  // relabelled for the stored env's task
  EXPECT_EQ(d->masks, given->masks);
  // A stored env of other dims is checked like one named by the file name, and says where it
  // came from; an unknown stored name is refused naming the key.
  raw.env = "antmaze-large-navigate-v0";
  ASSERT_TRUE(SaveOgbenchNpz(path, raw).ok());
  EXPECT_TRUE(ErrorMentions(LoadNpzDataset(path, nullptr).status(),
                            {path, "'observations'", "29", "inferred from the file's dfc_env"}));
  raw.env = "no-such-env-v0";
  ASSERT_TRUE(SaveOgbenchNpz(path, raw).ok());
  EXPECT_TRUE(
      ErrorMentions(LoadNpzDataset(path, nullptr).status(), {path, "'dfc_env'", "no-such-env-v0"}));
}

TEST(NpzDatasetTest, OgbenchWithoutQposCannotBeRelabelled) {
  const ScopedTempDir tmp;
  const std::string path = tmp.path() + "/noqpos.npz";
  OgbenchEpisodes raw = PointmazeEpisodes();
  raw.qpos_dim = 0;
  raw.qpos.clear();
  ASSERT_TRUE(SaveOgbenchNpz(path, raw).ok());
  const tasks::TaskInfo task = Task("pointmaze-medium-navigate-v0");
  EXPECT_TRUE(ErrorMentions(LoadNpzDataset(path, &task).status(), {path, "'qpos'", "relabel"}));
}

TEST(NpzDatasetTest, OgbenchFileForAnotherEnvNamesBothDims) {
  const ScopedTempDir tmp;
  const std::string path = tmp.path() + "/episodes.npz";
  ASSERT_TRUE(SaveOgbenchNpz(path, PointmazeEpisodes()).ok());
  const tasks::TaskInfo ant = Task("antmaze-medium-navigate-v0");
  EXPECT_TRUE(ErrorMentions(LoadNpzDataset(path, &ant).status(),
                            {path, "'observations'", "width 2", "obs_dim 29"}));
  // The same check applies when the env comes from the file name.
  const std::string named = tmp.path() + "/antmaze-large-navigate-v0.npz";
  ASSERT_TRUE(SaveOgbenchNpz(named, PointmazeEpisodes()).ok());
  EXPECT_TRUE(ErrorMentions(LoadNpzDataset(named, nullptr).status(),
                            {named, "'observations'", "29", "inferred from the file name"}));
}

TEST(NpzDatasetTest, OgbenchFileCutMidEpisodeIsRefused) {
  const ScopedTempDir tmp;
  const std::string path = tmp.path() + "/cut.npz";
  OgbenchEpisodes raw = PointmazeEpisodes();
  raw.terminals.back() = 0;
  ASSERT_TRUE(SaveOgbenchNpz(path, raw).ok());
  const tasks::TaskInfo task = Task("pointmaze-medium-navigate-v0");
  EXPECT_TRUE(
      ErrorMentions(LoadNpzDataset(path, &task).status(), {path, "'terminals'", "last row"}));
}

TEST(NpzDatasetTest, OgbenchWithStoredRewardsAndMasksNeedsNoTask) {
  const ScopedTempDir tmp;
  const std::string path = tmp.path() + "/relabelled.npz";
  const OgbenchEpisodes raw = PointmazeEpisodes();
  std::vector<float> rewards(raw.rows()), masks(raw.rows(), 1.0f);
  for (std::int64_t i = 0; i < raw.rows(); ++i) rewards[i] = static_cast<float>(i);
  const std::vector<bool> terminals(raw.terminals.begin(), raw.terminals.end());
  ASSERT_TRUE(WriteNpz(path,
                       {{"observations", MakeNpyF32(raw.observations, {raw.rows(), 2})},
                        {"actions", MakeNpyF32(raw.actions, {raw.rows(), 2})},
                        {"terminals", MakeNpyBool(terminals, {raw.rows()})},
                        {"rewards", MakeNpyF32(rewards, {raw.rows()})},
                        {"masks", MakeNpyF32(masks, {raw.rows()})}},
                       true)
                  .ok());
  StatusOr<Dataset> d = LoadNpzDataset(path, nullptr);
  ASSERT_TRUE(d.ok()) << d.status().message();
  EXPECT_EQ(d->format, "ogbench_npz");
  ASSERT_EQ(d->size(), 12);
  EXPECT_EQ(d->rewards[0], 0.0f);
  EXPECT_EQ(d->rewards[4], 5.0f);  // stored row 5: episode 1's first step
  EXPECT_EQ(d->qpos_dim, 0);
}

Dataset GenericDataset() {
  Dataset d;
  d.obs_dim = 3;
  d.action_dim = 2;
  d.qpos_dim = 4;
  d.qvel_dim = 1;
  const int n = 6;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < 3; ++j) {
      d.observations.push_back(i + 0.25f * j);
      d.next_observations.push_back(i + 1 + 0.25f * j);
    }
    d.actions.push_back(0.5f - 0.1f * i);
    d.actions.push_back(-0.3f);
    d.rewards.push_back(i == 5 ? 10.0f : -1.0f);
    d.masks.push_back(i == 5 ? 0.0f : 1.0f);
    d.terminals.push_back(i == 2 || i == 5 ? 1.0f : 0.0f);
    for (int j = 0; j < 4; ++j) d.qpos.push_back(i * 10.0f + j);
    d.qvel.push_back(-i);
  }
  return d;
}

using dfc::testing::ExpectSameColumns;

TEST(NpzDatasetTest, GenericLayoutRoundTrips) {
  const ScopedTempDir tmp;
  const std::string dir = tmp.path();
  const Dataset original = GenericDataset();
  for (bool compress : {true, false}) {
    const std::string path = dir + (compress ? "/deflate.npz" : "/stored.npz");
    ASSERT_TRUE(SaveNpzDataset(original, path, compress).ok());
    StatusOr<Dataset> back = LoadNpzDataset(path, nullptr);
    ASSERT_TRUE(back.ok()) << back.status().message();
    EXPECT_EQ(back->format, "npz");
    EXPECT_EQ(back->source, path);
    ExpectSameColumns(original, *back);
    EXPECT_EQ(back->episodes(), 2);
  }
}

TEST(NpzDatasetTest, GenericWithoutQposRoundTrips) {
  const ScopedTempDir tmp;
  const std::string path = tmp.path() + "/plain.npz";
  Dataset original = GenericDataset();
  original.qpos_dim = original.qvel_dim = 0;
  original.qpos.clear();
  original.qvel.clear();
  ASSERT_TRUE(SaveNpzDataset(original, path).ok());
  StatusOr<NpzReader> reader = NpzReader::Open(path);
  ASSERT_TRUE(reader.ok());
  EXPECT_FALSE(reader->Has("qpos"));
  StatusOr<Dataset> back = LoadNpzDataset(path, nullptr);
  ASSERT_TRUE(back.ok()) << back.status().message();
  ExpectSameColumns(original, *back);
}

TEST(NpzDatasetTest, GenericConvertsDtypesAndSqueezesColumnVectors) {
  const ScopedTempDir tmp;
  // What an FQL pipeline dict saved from numpy might look like: float64 observations, (N, 1)
  // float64 rewards, bool terminals, int64 masks, and no qpos.
  const std::string path = tmp.path() + "/fql.npz";
  ASSERT_TRUE(WriteNpz(path,
                       {{"observations", MakeNpyF64({0, 1, 2, 3}, {2, 2})},
                        {"actions", MakeNpyF64({1.5, -0.25}, {2, 1})},
                        {"rewards", MakeNpyF64({0.5, -1}, {2, 1})},
                        {"next_observations", MakeNpyF64({2, 3, 4, 5}, {2, 2})},
                        {"terminals", MakeNpyBool({false, true}, {2, 1})},
                        {"masks", MakeNpyI64({1, 0}, {2})}},
                       true)
                  .ok());
  StatusOr<Dataset> d = LoadNpzDataset(path, nullptr);
  ASSERT_TRUE(d.ok()) << d.status().message();
  EXPECT_EQ(d->obs_dim, 2);
  EXPECT_EQ(d->action_dim, 1);
  EXPECT_EQ(d->observations, (std::vector<float>{0, 1, 2, 3}));
  EXPECT_EQ(d->actions, (std::vector<float>{kActionClip, -0.25f}));
  EXPECT_EQ(d->rewards, (std::vector<float>{0.5f, -1.0f}));
  EXPECT_EQ(d->terminals, (std::vector<float>{0, 1}));
  EXPECT_EQ(d->masks, (std::vector<float>{1, 0}));
  EXPECT_EQ(d->qpos_dim, 0);
}

TEST(NpzDatasetTest, GenericDerivesMasksOrTerminalsWhenOneIsMissing) {
  const ScopedTempDir tmp;
  const std::string dir = tmp.path();
  // Rows 0-1 are one episode (row 1's successor is not row 2's observation), rows 2-3 another.
  const NpyArray obs = MakeNpyF32({0, 1, 7, 8}, {4, 1});
  const NpyArray next = MakeNpyF32({1, 2, 8, 9}, {4, 1});
  const NpyArray actions = MakeNpyF32({0, 0, 0, 0}, {4, 1});
  const NpyArray rewards = MakeNpyF32({0, 0, 0, 1}, {4});

  const std::string no_masks = dir + "/no_masks.npz";
  ASSERT_TRUE(WriteNpz(no_masks,
                       {{"observations", obs},
                        {"actions", actions},
                        {"rewards", rewards},
                        {"next_observations", next},
                        {"terminals", MakeNpyF32({0, 0, 0, 1}, {4})}},
                       true)
                  .ok());
  StatusOr<Dataset> a = LoadNpzDataset(no_masks, nullptr);
  ASSERT_TRUE(a.ok()) << a.status().message();
  EXPECT_EQ(a->masks, (std::vector<float>{1, 1, 1, 0}));
  EXPECT_EQ(a->terminals, (std::vector<float>{0, 0, 0, 1}));

  const std::string no_terminals = dir + "/no_terminals.npz";
  ASSERT_TRUE(WriteNpz(no_terminals,
                       {{"observations", obs},
                        {"actions", actions},
                        {"rewards", rewards},
                        {"next_observations", next},
                        {"masks", MakeNpyF32({1, 1, 1, 0}, {4})}},
                       true)
                  .ok());
  StatusOr<Dataset> b = LoadNpzDataset(no_terminals, nullptr);
  ASSERT_TRUE(b.ok()) << b.status().message();
  EXPECT_EQ(b->terminals, (std::vector<float>{0, 1, 0, 1}));
  EXPECT_EQ(b->masks, (std::vector<float>{1, 1, 1, 0}));
  EXPECT_EQ(b->episodes(), 2);
}

TEST(NpzDatasetTest, GenericFileIsCheckedAgainstTheGivenEnv) {
  const ScopedTempDir tmp;
  const std::string path = tmp.path() + "/generic.npz";
  ASSERT_TRUE(SaveNpzDataset(GenericDataset(), path).ok());
  const tasks::TaskInfo task = Task("pointmaze-medium-navigate-v0");
  EXPECT_TRUE(ErrorMentions(LoadNpzDataset(path, &task).status(),
                            {path, "'observations'", "width 3", "obs_dim 2"}));
}

// The corrupted-file suite: each error names the file and the key where there is one.
class NpzDatasetCorruptTest : public ::testing::Test {
 protected:
  // A valid OGBench file's members, to be edited by each test.
  std::vector<std::pair<std::string, NpyArray>> OgbenchArrays() const {
    const OgbenchEpisodes raw = PointmazeEpisodes();
    const std::vector<bool> terminals(raw.terminals.begin(), raw.terminals.end());
    return {{"observations", MakeNpyF32(raw.observations, {raw.rows(), 2})},
            {"actions", MakeNpyF32(raw.actions, {raw.rows(), 2})},
            {"terminals", MakeNpyBool(terminals, {raw.rows()})},
            {"qpos", MakeNpyF32(raw.qpos, {raw.rows(), 2})},
            {"qvel", MakeNpyF32(raw.qvel, {raw.rows(), 2})}};
  }

  void Replace(std::vector<std::pair<std::string, NpyArray>>& arrays, const std::string& key,
               NpyArray array) const {
    for (auto& entry : arrays) {
      if (entry.first == key) entry.second = std::move(array);
    }
  }

  Status Load(const std::string& path) const { return LoadNpzDataset(path, &task_).status(); }

  ScopedTempDir tmp_;
  std::string dir_ = tmp_.path();
  tasks::TaskInfo task_ = Task("pointmaze-medium-navigate-v0");
};

TEST_F(NpzDatasetCorruptTest, NotAZip) {
  const std::string path = dir_ + "/text.npz";
  WriteBytes(path, std::string("this is a csv, not a zip\n"));
  EXPECT_TRUE(ErrorMentions(Load(path), {path, "zip archive"}));
}

TEST_F(NpzDatasetCorruptTest, TruncatedZip) {
  const std::string full = dir_ + "/full.npz";
  ASSERT_TRUE(WriteNpz(full, OgbenchArrays(), true).ok());
  const std::vector<char> bytes = ReadBytes(full);
  const std::string path = dir_ + "/truncated.npz";
  WriteBytes(path, std::vector<char>(bytes.begin(), bytes.begin() + bytes.size() * 2 / 3));
  EXPECT_TRUE(ErrorMentions(Load(path), {path}));
}

TEST_F(NpzDatasetCorruptTest, MemberThatIsNotNpy) {
  const std::string path = dir_ + "/text_member.npz";
  std::vector<std::pair<std::string, std::vector<char>>> members;
  for (const auto& [key, array] : OgbenchArrays()) {
    members.emplace_back(key + ".npy", SerializeNpy(array));
  }
  members[1].second = std::vector<char>{'1', ',', '2', '\n'};  // actions.npy as text
  WriteZipMembers(path, members);
  EXPECT_TRUE(ErrorMentions(Load(path), {path, "'actions'", "not a .npy"}));
}

TEST_F(NpzDatasetCorruptTest, NpyWithABadHeader) {
  const std::string path = dir_ + "/bad_header.npz";
  std::vector<std::pair<std::string, std::vector<char>>> members;
  for (const auto& [key, array] : OgbenchArrays()) {
    members.emplace_back(key + ".npy", SerializeNpy(array));
  }
  std::vector<char>& obs = members[0].second;
  const std::string header(obs.begin(), obs.begin() + 128);
  const std::size_t shape = header.find("'shape'");
  ASSERT_NE(shape, std::string::npos);
  obs[shape + 1] = 'X';  // 'Xhape': an unknown key, and no shape
  WriteZipMembers(path, members);
  EXPECT_TRUE(ErrorMentions(Load(path), {path, "'observations'", "bad npy header"}));
}

TEST_F(NpzDatasetCorruptTest, TruncatedNpyData) {
  const std::string path = dir_ + "/short_data.npz";
  std::vector<std::pair<std::string, std::vector<char>>> members;
  for (const auto& [key, array] : OgbenchArrays()) {
    members.emplace_back(key + ".npy", SerializeNpy(array));
  }
  std::vector<char>& qpos = members[3].second;
  qpos.erase(qpos.end() - 8, qpos.end());  // qpos loses its last row
  WriteZipMembers(path, members);
  EXPECT_TRUE(ErrorMentions(Load(path), {path, "'qpos'", "truncated"}));
}

TEST_F(NpzDatasetCorruptTest, RaggedLengths) {
  const std::string path = dir_ + "/ragged.npz";
  auto arrays = OgbenchArrays();
  Replace(arrays, "actions", MakeNpyF32(std::vector<float>(2 * 14, 0.0f), {14, 2}));
  ASSERT_TRUE(WriteNpz(path, arrays, true).ok());
  EXPECT_TRUE(ErrorMentions(Load(path), {path, "'actions'", "14 rows", "15"}));
}

TEST_F(NpzDatasetCorruptTest, WrongRank) {
  const std::string path = dir_ + "/rank.npz";
  auto arrays = OgbenchArrays();
  Replace(arrays, "observations", MakeNpyF32(std::vector<float>(30, 0.0f), {15, 2, 1}));
  ASSERT_TRUE(WriteNpz(path, arrays, true).ok());
  EXPECT_TRUE(ErrorMentions(Load(path), {path, "'observations'", "(15, 2, 1)", "(N, obs_dim)"}));
  Replace(arrays, "observations", MakeNpyF32(std::vector<float>(30, 0.0f), {15, 2}));
  Replace(arrays, "terminals", MakeNpyF32(std::vector<float>(30, 0.0f), {15, 2}));
  ASSERT_TRUE(WriteNpz(path, arrays, true).ok());
  EXPECT_TRUE(ErrorMentions(Load(path), {path, "'terminals'", "(N,) or (N, 1)"}));
}

TEST_F(NpzDatasetCorruptTest, NanInRewards) {
  const std::string path = dir_ + "/nan.npz";
  Dataset d = GenericDataset();
  std::vector<std::pair<std::string, NpyArray>> arrays = {
      {"observations", MakeNpyF32(d.observations, {6, 3})},
      {"actions", MakeNpyF32(d.actions, {6, 2})},
      {"rewards", MakeNpyF64({0, 0, 0, std::nan(""), 0, 0}, {6})},
      {"next_observations", MakeNpyF32(d.next_observations, {6, 3})},
      {"terminals", MakeNpyF32(d.terminals, {6})}};
  ASSERT_TRUE(WriteNpz(path, arrays, true).ok());
  EXPECT_TRUE(ErrorMentions(LoadNpzDataset(path, nullptr).status(),
                            {path, "'rewards'", "non-finite", "row 3"}));
  // And SaveNpzDataset refuses to write one.
  d.rewards[2] = INFINITY;
  EXPECT_TRUE(ErrorMentions(SaveNpzDataset(d, dir_ + "/out.npz"), {"rewards", "row 2"}));
}

TEST_F(NpzDatasetCorruptTest, MissingActions) {
  const std::string path = dir_ + "/no_actions.npz";
  auto arrays = OgbenchArrays();
  arrays.erase(arrays.begin() + 1);
  ASSERT_TRUE(WriteNpz(path, arrays, true).ok());
  EXPECT_TRUE(ErrorMentions(Load(path), {path, "'actions'", "missing"}));
  // Generic layout too.
  Dataset d = GenericDataset();
  const std::string generic = dir_ + "/generic_no_actions.npz";
  ASSERT_TRUE(WriteNpz(generic,
                       {{"observations", MakeNpyF32(d.observations, {6, 3})},
                        {"rewards", MakeNpyF32(d.rewards, {6})},
                        {"next_observations", MakeNpyF32(d.next_observations, {6, 3})},
                        {"terminals", MakeNpyF32(d.terminals, {6})}},
                       true)
                  .ok());
  EXPECT_TRUE(
      ErrorMentions(LoadNpzDataset(generic, nullptr).status(), {generic, "'actions'", "missing"}));
}

TEST_F(NpzDatasetCorruptTest, WrongDimsForTheEnv) {
  const std::string path = dir_ + "/wide_actions.npz";
  auto arrays = OgbenchArrays();
  Replace(arrays, "actions", MakeNpyF32(std::vector<float>(15 * 3, 0.0f), {15, 3}));
  ASSERT_TRUE(WriteNpz(path, arrays, true).ok());
  EXPECT_TRUE(ErrorMentions(Load(path), {path, "'actions'", "width 3", "action_dim 2"}));
}

TEST_F(NpzDatasetCorruptTest, TerminalsThatAreNotFlags) {
  const std::string path = dir_ + "/flags.npz";
  auto arrays = OgbenchArrays();
  std::vector<float> terminals(15, 0.0f);
  terminals[4] = 2.0f;
  Replace(arrays, "terminals", MakeNpyF32(terminals, {15}));
  ASSERT_TRUE(WriteNpz(path, arrays, true).ok());
  EXPECT_TRUE(ErrorMentions(Load(path), {path, "'terminals'", "row 4", "0 or 1"}));
}

TEST_F(NpzDatasetCorruptTest, UnsupportedDtype) {
  const std::string path = dir_ + "/complex.npz";
  auto arrays = OgbenchArrays();
  NpyArray bad;
  bad.dtype = "<f4";
  bad.shape = {15, 2};
  bad.data.assign(15 * 2 * 4, 0);
  Replace(arrays, "qvel", bad);
  std::vector<std::pair<std::string, std::vector<char>>> members;
  for (const auto& [key, array] : arrays) members.emplace_back(key + ".npy", SerializeNpy(array));
  std::vector<char>& qvel = members[4].second;
  const std::string header(qvel.begin(), qvel.begin() + 128);
  qvel[header.find("<f4")] = '>';
  WriteZipMembers(path, members);
  EXPECT_TRUE(ErrorMentions(Load(path), {path, "'qvel'", "big-endian"}));
}

}  // namespace
}  // namespace dfc::replay
