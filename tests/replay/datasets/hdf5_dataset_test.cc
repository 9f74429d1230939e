#include "replay/datasets/hdf5_dataset.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/tasks/task_registry.h"
#include "replay/datasets/hdf5_file.h"
#include "tests/support/temp_dir.h"

namespace dfc::replay {
namespace {

namespace fs = std::filesystem;

std::string TempPath(const std::string& name) { return dfc::testing::ProcessTempDir().File(name); }

bool Contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

// Expects an error whose message names `file` and every one of `needles`.
void ExpectError(const Status& s, const std::string& file, std::vector<std::string> needles) {
  ASSERT_FALSE(s.ok()) << "expected an error naming " << file;
  EXPECT_TRUE(Contains(s.message(), file)) << s.message();
  for (const std::string& n : needles) EXPECT_TRUE(Contains(s.message(), n)) << s.message();
}

// obs row i = (i, 10 i, 100 i, ...): distinct rows, so each next_observation is recognisable.
D4rlArrays Ramp(std::int64_t n, int obs_dim, int action_dim) {
  D4rlArrays a;
  a.obs_dim = obs_dim;
  a.action_dim = action_dim;
  for (std::int64_t i = 0; i < n; ++i) {
    float scale = 1;
    for (int j = 0; j < obs_dim; ++j, scale *= 10) a.observations.push_back(i * scale);
    for (int j = 0; j < action_dim; ++j) a.actions.push_back(0.1f * j - 0.05f * i);
    a.rewards.push_back(0.5f * i);
    a.terminals.push_back(0);
  }
  return a;
}

std::vector<float> Row(const D4rlArrays& a, std::int64_t i) {
  return {a.observations.begin() + i * a.obs_dim, a.observations.begin() + (i + 1) * a.obs_dim};
}

std::vector<float> Row(const std::vector<float>& v, std::int64_t i, int width) {
  return {v.begin() + i * width, v.begin() + (i + 1) * width};
}

// The hand-built file: 7 rows; episode A = rows 0-2 ending by timeout at row 2, episode B = rows
// 3-4 ending by a terminal at row 4, episode C = rows 5-6 cut by the end of the file. Stored with
// the quirks real files have: float64 rewards, float 0/1 terminals, (N,1) rewards, a metadata
// string, nested infos/.
D4rlArrays HandBuilt() {
  D4rlArrays a = Ramp(7, 2, 1);
  a.terminals = {0, 0, 0, 0, 1, 0, 0};
  a.timeouts = {0, 0, 1, 0, 0, 0, 0};
  a.qpos_dim = 3;
  a.qvel_dim = 2;
  for (int i = 0; i < 7; ++i) {
    for (int j = 0; j < 3; ++j) a.qpos.push_back(i + 0.1f * j);
    for (int j = 0; j < 2; ++j) a.qvel.push_back(-i - 0.1f * j);
  }
  return a;
}

D4rlWriteOptions Quirks() {
  D4rlWriteOptions o;
  o.rewards_type = Hdf5StoredType::kFloat64;
  o.terminals_type = Hdf5StoredType::kFloat32;
  o.column_rewards = true;
  o.metadata_strings = {{"algorithm", "DAPG"}, {"policy/nonlinearity", "tanh"}};
  o.extra_infos = {{"goal", std::vector<float>(14, 0.5f)}};
  return o;
}

// Kept rows of HandBuilt() under qlearning_dataset: 0, 1, (2 timeout), 3, 4, 5, (6 last row).
const std::vector<std::int64_t> kHandBuiltKept = {0, 1, 3, 4, 5};

TEST(D4rlHdf5Test, QlearningSemanticsOnAHandBuiltFile) {
  const std::string path = TempPath("hopper_hand.hdf5");
  const D4rlArrays raw = HandBuilt();
  ASSERT_TRUE(SaveD4rlHdf5(raw, path, Quirks()).ok());

  StatusOr<Dataset> d = LoadHdf5Dataset(path, nullptr);
  ASSERT_TRUE(d.ok()) << d.status().message();
  EXPECT_EQ(d->format, "d4rl_hdf5");
  EXPECT_EQ(d->source, path);
  EXPECT_EQ(d->obs_dim, 2);
  EXPECT_EQ(d->action_dim, 1);
  ASSERT_EQ(d->size(), 5);
  for (std::size_t p = 0; p < kHandBuiltKept.size(); ++p) {
    const std::int64_t i = kHandBuiltKept[p];
    EXPECT_EQ(Row(d->observations, p, 2), Row(raw, i)) << "row " << p;
    EXPECT_EQ(Row(d->next_observations, p, 2), Row(raw, i + 1)) << "row " << p;
    EXPECT_FLOAT_EQ(d->actions[p], raw.actions[i]);
    EXPECT_FLOAT_EQ(d->rewards[p], raw.rewards[i]);  // not antmaze: as stored
    EXPECT_EQ(Row(d->qpos, p, 3), Row(raw.qpos, i, 3));
    EXPECT_EQ(Row(d->qvel, p, 2), Row(raw.qvel, i, 2));
  }
  EXPECT_EQ(d->qpos_dim, 3);
  EXPECT_EQ(d->qvel_dim, 2);
  // mask = 1 - terminal; boundary = terminal, obs mismatch (after the timeout) or the last row.
  EXPECT_EQ(d->masks, (std::vector<float>{1, 1, 1, 0, 1}));
  EXPECT_EQ(d->terminals, (std::vector<float>{0, 1, 0, 1, 1}));
  EXPECT_EQ(d->episodes(), 3);
}

TEST(D4rlHdf5Test, BoolEnumTerminalsAndTimeoutsReadAsFlags) {
  const std::string path = TempPath("bool_terminals.hdf5");
  D4rlWriteOptions o;  // defaults: float32 rewards (N,), h5py-style bool terminals / timeouts
  o.column_terminals = true;
  ASSERT_TRUE(SaveD4rlHdf5(HandBuilt(), path, o).ok());
  {
    StatusOr<Hdf5File> f = Hdf5File::OpenReadOnly(path);
    ASSERT_TRUE(f.ok());
    StatusOr<Hdf5Entry> e = f->Describe("terminals");
    ASSERT_TRUE(e.ok());
    EXPECT_EQ(e->kind, Hdf5Kind::kBool);
    EXPECT_EQ(e->shape, (std::vector<std::int64_t>{7, 1}));
  }
  StatusOr<Dataset> d = LoadHdf5Dataset(path, nullptr);
  ASSERT_TRUE(d.ok()) << d.status().message();
  ASSERT_EQ(d->size(), 5);
  EXPECT_EQ(d->masks, (std::vector<float>{1, 1, 1, 0, 1}));
  EXPECT_EQ(d->terminals, (std::vector<float>{0, 1, 0, 1, 1}));
}

// The writer stores D4RL's own names (the keys of column_keys.h's D4RL column and its raw
// flags), so files it writes read like real D4RL files elsewhere; spelled out here on purpose.
TEST(D4rlHdf5Test, WriterStoresD4rlsKeys) {
  const std::string path = TempPath("keys.hdf5");
  ASSERT_TRUE(SaveD4rlHdf5(HandBuilt(), path).ok());
  StatusOr<Hdf5File> f = Hdf5File::OpenReadOnly(path);
  ASSERT_TRUE(f.ok()) << f.status().message();
  StatusOr<std::vector<Hdf5Entry>> entries = f->ListDatasets();
  ASSERT_TRUE(entries.ok()) << entries.status().message();
  std::vector<std::string> keys;
  for (const Hdf5Entry& e : *entries) keys.push_back(e.path);
  std::sort(keys.begin(), keys.end());
  EXPECT_EQ(keys, (std::vector<std::string>{"actions", "infos/qpos", "infos/qvel", "observations",
                                            "rewards", "terminals", "timeouts"}));
}

TEST(D4rlHdf5Test, AntmazeConventionFromTheFileName) {
  const std::string path = TempPath("antmaze-toy-v2.hdf5");
  const D4rlArrays raw = HandBuilt();
  ASSERT_TRUE(SaveD4rlHdf5(raw, path, Quirks()).ok());
  StatusOr<Dataset> d = LoadHdf5Dataset(path, nullptr);
  ASSERT_TRUE(d.ok()) << d.status().message();
  ASSERT_EQ(d->size(), 5);
  for (std::size_t p = 0; p < kHandBuiltKept.size(); ++p) {
    EXPECT_FLOAT_EQ(d->rewards[p], raw.rewards[kHandBuiltKept[p]] - 1.0f) << "row " << p;
  }
  EXPECT_EQ(d->masks, (std::vector<float>{1, 1, 1, 0, 1}));
  // Boundaries only where the next kept row is not this row's next observation (after the
  // timeout-skipped row 2) and at the end; the terminal at row 4 is a goal hit, not a boundary,
  // because row 5 continues from it.
  EXPECT_EQ(d->terminals, (std::vector<float>{0, 1, 0, 0, 1}));
}

TEST(D4rlHdf5Test, AntmazeConventionFromTheTaskAndDimsChecked) {
  StatusOr<tasks::TaskInfo> task = tasks::FindTask("antmaze-umaze-v2");
  ASSERT_TRUE(task.ok()) << task.status().message();
  D4rlArrays raw = Ramp(6, task->obs_dim, task->action_dim);
  raw.terminals = {0, 0, 1, 0, 0, 0};
  raw.timeouts = {0, 0, 0, 0, 0, 0};
  const std::string path = TempPath("umaze_no_name_hint.hdf5");
  ASSERT_TRUE(SaveD4rlHdf5(raw, path).ok());
  StatusOr<Dataset> d = LoadHdf5Dataset(path, &*task);
  ASSERT_TRUE(d.ok()) << d.status().message();
  ASSERT_EQ(d->size(), 5);
  EXPECT_EQ(d->rewards, (std::vector<float>{-1.0f, -0.5f, 0.0f, 0.5f, 1.0f}));
  EXPECT_EQ(d->masks, (std::vector<float>{1, 1, 0, 1, 1}));
  EXPECT_EQ(d->terminals, (std::vector<float>{0, 0, 0, 0, 1}));
  // The same file without the task: a plain D4RL file, so the terminal is a boundary.
  StatusOr<Dataset> plain = LoadHdf5Dataset(path, nullptr);
  ASSERT_TRUE(plain.ok());
  EXPECT_EQ(plain->rewards, (std::vector<float>{0.0f, 0.5f, 1.0f, 1.5f, 2.0f}));
  EXPECT_EQ(plain->terminals, (std::vector<float>{0, 0, 1, 0, 1}));
}

TEST(D4rlHdf5Test, WithoutTimeoutsTheTaskStepLimitSkipsRowsAsD4rlDoes) {
  tasks::TaskInfo task;
  task.name = "toy-v0";
  task.family = tasks::Family::kD4rl;
  task.obs_dim = 2;
  task.action_dim = 1;
  task.max_episode_steps = 3;
  D4rlArrays raw = Ramp(8, 2, 1);
  raw.terminals = {0, 1, 0, 0, 0, 0, 0, 0};
  const std::string path = TempPath("no_timeouts.hdf5");
  ASSERT_TRUE(SaveD4rlHdf5(raw, path).ok());

  StatusOr<Dataset> d = LoadHdf5Dataset(path, &task);
  ASSERT_TRUE(d.ok()) << d.status().message();
  // Step counter (limit - 1 = 2): row 0 -> 0, row 1 (terminal) resets to 0 but is kept and
  // counted, so row 2 counts 1 (D4RL's off-by-one after a terminal), row 3 counts 2 -> skipped,
  // rows 4, 5 kept, row 6 counts 2 -> skipped, row 7 is the last row.
  const std::vector<std::int64_t> kept = {0, 1, 2, 4, 5};
  ASSERT_EQ(d->size(), static_cast<std::int64_t>(kept.size()));
  for (std::size_t p = 0; p < kept.size(); ++p) {
    EXPECT_EQ(Row(d->next_observations, p, 2), Row(raw, kept[p] + 1)) << "row " << p;
  }
  EXPECT_EQ(d->terminals, (std::vector<float>{0, 1, 1, 0, 1}));

  // Without a task there is no limit to count against: only the last row goes.
  StatusOr<Dataset> all = LoadHdf5Dataset(path, nullptr);
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->size(), 7);
}

TEST(D4rlHdf5Test, ActionsAreClipped) {
  D4rlArrays raw = Ramp(3, 2, 2);
  raw.actions = {1.5f, -3.0f, 0.25f, 1.0f, 0, 0};
  const std::string path = TempPath("clip.hdf5");
  ASSERT_TRUE(SaveD4rlHdf5(raw, path).ok());
  StatusOr<Dataset> d = LoadHdf5Dataset(path, nullptr);
  ASSERT_TRUE(d.ok()) << d.status().message();
  EXPECT_EQ(d->actions, (std::vector<float>{kActionClip, -kActionClip, 0.25f, kActionClip}));
}

Dataset SmallGeneric() {
  Dataset d;
  d.obs_dim = 3;
  d.action_dim = 2;
  d.qpos_dim = 2;
  d.qvel_dim = 1;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 3; ++j) {
      d.observations.push_back(i + 0.25f * j);
      d.next_observations.push_back(i + 1 + 0.25f * j);
    }
    d.actions.push_back(0.5f - 0.1f * i);
    d.actions.push_back(-0.5f + 0.2f * i);
    d.rewards.push_back(-1.0f + i);
    d.masks.push_back(i == 1 ? 0.0f : 1.0f);
    d.terminals.push_back(i == 1 || i == 3 ? 1.0f : 0.0f);
    d.qpos.push_back(i);
    d.qpos.push_back(-i);
    d.qvel.push_back(0.5f * i);
  }
  return d;
}

TEST(GenericHdf5Test, RoundTripIsIdenticalAndAtomic) {
  const std::string path = TempPath("roundtrip.hdf5");
  const Dataset d = SmallGeneric();
  ASSERT_TRUE(SaveHdf5Dataset(d, path).ok());
  for (const auto& entry : fs::directory_iterator(fs::path(path).parent_path())) {
    EXPECT_FALSE(Contains(entry.path().string(), "roundtrip.hdf5.tmp")) << entry.path();
  }
  StatusOr<Dataset> back = LoadHdf5Dataset(path, nullptr);
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->format, "hdf5");
  EXPECT_EQ(back->source, path);
  EXPECT_EQ(back->obs_dim, d.obs_dim);
  EXPECT_EQ(back->action_dim, d.action_dim);
  EXPECT_EQ(back->qpos_dim, d.qpos_dim);
  EXPECT_EQ(back->qvel_dim, d.qvel_dim);
  EXPECT_EQ(back->observations, d.observations);
  EXPECT_EQ(back->actions, d.actions);
  EXPECT_EQ(back->rewards, d.rewards);
  EXPECT_EQ(back->next_observations, d.next_observations);
  EXPECT_EQ(back->masks, d.masks);
  EXPECT_EQ(back->terminals, d.terminals);
  EXPECT_EQ(back->qpos, d.qpos);
  EXPECT_EQ(back->qvel, d.qvel);

  // Saving again replaces the file in place.
  Dataset shorter = d;
  shorter.qpos_dim = shorter.qvel_dim = 0;
  shorter.qpos.clear();
  shorter.qvel.clear();
  ASSERT_TRUE(SaveHdf5Dataset(shorter, path).ok());
  back = LoadHdf5Dataset(path, nullptr);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->qpos_dim, 0);
  EXPECT_TRUE(back->qpos.empty());
}

TEST(GenericHdf5Test, FailedSaveLeavesNoTemporary) {
  Dataset d = SmallGeneric();
  const std::string dir = TempPath("missing_dir");
  fs::remove_all(dir);
  const std::string path = dir + "/out.hdf5";
  Status s = SaveHdf5Dataset(d, path);
  ExpectError(s, path, {});
  EXPECT_FALSE(fs::exists(dir));
  d.masks.pop_back();  // inconsistent dataset: refused before anything is written
  const std::string path2 = TempPath("inconsistent.hdf5");
  ExpectError(SaveHdf5Dataset(d, path2), path2, {"'masks'"});
  EXPECT_FALSE(fs::exists(path2));
}

TEST(GenericHdf5Test, MissingMasksOrTerminalsAreDerived) {
  const Dataset d = SmallGeneric();
  const std::string path = TempPath("no_masks.hdf5");
  {
    StatusOr<Hdf5File> f = Hdf5File::Create(path);
    ASSERT_TRUE(f.ok());
    ASSERT_TRUE(f->Write("observations", {4, 3}, d.observations).ok());
    ASSERT_TRUE(f->Write("actions", {4, 2}, d.actions).ok());
    ASSERT_TRUE(f->Write("rewards", {4, 1}, d.rewards).ok());
    ASSERT_TRUE(f->Write("next_observations", {4, 3}, d.next_observations).ok());
    ASSERT_TRUE(f->Write("terminals", {4}, {0, 1, 0, 1}, Hdf5StoredType::kBool).ok());
    ASSERT_TRUE(f->Close().ok());
  }
  StatusOr<Dataset> a = LoadHdf5Dataset(path, nullptr);
  ASSERT_TRUE(a.ok()) << a.status().message();
  EXPECT_EQ(a->masks, (std::vector<float>{1, 0, 1, 0}));
  EXPECT_EQ(a->terminals, (std::vector<float>{0, 1, 0, 1}));

  // Masks only, and next_observations that break after row 1: terminals from the mismatch.
  const std::string path2 = TempPath("no_terminals.hdf5");
  std::vector<float> next = d.next_observations;
  next[3 * 1] = 99;  // row 1's next obs no longer equals row 2's obs
  {
    StatusOr<Hdf5File> f = Hdf5File::Create(path2);
    ASSERT_TRUE(f.ok());
    ASSERT_TRUE(f->Write("observations", {4, 3}, d.observations).ok());
    ASSERT_TRUE(f->Write("actions", {4, 2}, d.actions).ok());
    ASSERT_TRUE(f->Write("rewards", {4}, d.rewards).ok());
    ASSERT_TRUE(f->Write("next_observations", {4, 3}, next).ok());
    ASSERT_TRUE(f->Write("masks", {4}, {1, 1, 0, 1}).ok());
    ASSERT_TRUE(f->Close().ok());
  }
  StatusOr<Dataset> b = LoadHdf5Dataset(path2, nullptr);
  ASSERT_TRUE(b.ok()) << b.status().message();
  EXPECT_EQ(b->masks, (std::vector<float>{1, 1, 0, 1}));
  EXPECT_EQ(b->terminals, (std::vector<float>{0, 1, 0, 1}));
}

// ---------------------------------------------------------------------------------------------
// Minari.

// 11 episodes (so episode_10 must sort after episode_9) of T = 3 steps; obs row t of episode k
// is (100 k + t, -(100 k + t)). Episode 4 is stored with T observations (Minari #199).
MinariArrays ElevenEpisodes() {
  MinariArrays m;
  m.dataset_id = "dfc/toy-v0";
  m.obs_dim = 2;
  m.action_dim = 1;
  for (int k = 0; k < 11; ++k) {
    MinariEpisode e;
    const int obs_rows = k == 4 ? 3 : 4;
    for (int t = 0; t < obs_rows; ++t) {
      e.observations.push_back(100.0f * k + t);
      e.observations.push_back(-(100.0f * k + t));
    }
    for (int t = 0; t < 3; ++t) {
      e.actions.push_back(0.01f * k);
      e.rewards.push_back(k + 0.1f * t);
      e.terminations.push_back(k % 2 == 0 && t == 2 ? 1.0f : 0.0f);
      e.truncations.push_back(k % 2 == 1 && t == 2 ? 1.0f : 0.0f);
    }
    m.episodes.push_back(std::move(e));
  }
  return m;
}

void CheckElevenEpisodes(const Dataset& d, const MinariLoadInfo& info) {
  EXPECT_EQ(d.format, "minari");
  EXPECT_EQ(d.obs_dim, 2);
  EXPECT_EQ(d.action_dim, 1);
  EXPECT_EQ(info.episodes, 11);
  EXPECT_EQ(info.steps, 33);
  EXPECT_EQ(info.short_episodes, 1);
  EXPECT_TRUE(info.had_metadata_json);
  ASSERT_EQ(d.size(), 33 - 1);
  std::int64_t row = 0;
  for (int k = 0; k < 11; ++k) {
    const int count = k == 4 ? 2 : 3;
    for (int t = 0; t < count; ++t, ++row) {
      EXPECT_EQ(d.observations[2 * row], 100.0f * k + t) << "episode " << k << " step " << t;
      EXPECT_EQ(d.next_observations[2 * row], 100.0f * k + t + 1);
      EXPECT_FLOAT_EQ(d.rewards[row], k + 0.1f * t);
      // The dropped last step of episode 4 took its (zero) termination with it.
      const bool terminated = k % 2 == 0 && t == 2;
      EXPECT_EQ(d.masks[row], terminated ? 0.0f : 1.0f);
      EXPECT_EQ(d.terminals[row], t == count - 1 ? 1.0f : 0.0f);
    }
  }
  EXPECT_EQ(d.episodes(), 11);
}

TEST(MinariTest, LoadsEpisodesInNumericOrderFromEveryPathForm) {
  const std::string dir = TempPath("minari_toy");
  fs::remove_all(dir);
  ASSERT_TRUE(SaveMinari(ElevenEpisodes(), dir).ok());
  ASSERT_TRUE(fs::exists(dir + "/data/main_data.hdf5"));
  ASSERT_TRUE(fs::exists(dir + "/data/metadata.json"));
  for (const std::string& path : {dir, dir + "/data", dir + "/data/main_data.hdf5"}) {
    SCOPED_TRACE(path);
    MinariLoadInfo info;
    StatusOr<Dataset> d = LoadMinari(path, &info);
    ASSERT_TRUE(d.ok()) << d.status().message();
    CheckElevenEpisodes(*d, info);
  }
  // Detected from content by the generic entry point too.
  MinariLoadInfo info;
  StatusOr<Dataset> d = LoadHdf5Dataset(dir + "/data/main_data.hdf5", nullptr, &info);
  ASSERT_TRUE(d.ok()) << d.status().message();
  CheckElevenEpisodes(*d, info);
}

// The writer stores Minari's own names in each episode group (the keys of column_keys.h's Minari
// column and its raw flags); spelled out here on purpose.
TEST(MinariTest, WriterStoresMinarisKeys) {
  const std::string dir = TempPath("minari_keys");
  fs::remove_all(dir);
  ASSERT_TRUE(SaveMinari(ElevenEpisodes(), dir).ok());
  StatusOr<Hdf5File> f = Hdf5File::OpenReadOnly(dir + "/data/main_data.hdf5");
  ASSERT_TRUE(f.ok()) << f.status().message();
  StatusOr<std::vector<Hdf5Entry>> entries = f->ListDatasets("episode_3");
  ASSERT_TRUE(entries.ok()) << entries.status().message();
  std::vector<std::string> keys;
  for (const Hdf5Entry& e : *entries) keys.push_back(e.path);
  std::sort(keys.begin(), keys.end());
  EXPECT_EQ(keys, (std::vector<std::string>{"episode_3/actions", "episode_3/observations",
                                            "episode_3/rewards", "episode_3/terminations",
                                            "episode_3/truncations"}));
}

TEST(MinariTest, LoadsWithoutMetadataJson) {
  const std::string dir = TempPath("minari_no_meta");
  fs::remove_all(dir);
  ASSERT_TRUE(SaveMinari(ElevenEpisodes(), dir).ok());
  fs::remove(dir + "/data/metadata.json");
  MinariLoadInfo info;
  StatusOr<Dataset> d = LoadMinari(dir, &info);
  ASSERT_TRUE(d.ok()) << d.status().message();
  EXPECT_FALSE(info.had_metadata_json);
  EXPECT_EQ(d->size(), 32);
}

// Rewrites one key of data/metadata.json.
void EditMetadata(const std::string& dir, const std::string& key, const nlohmann::json& value) {
  const std::string path = dir + "/data/metadata.json";
  std::ifstream in(path);
  nlohmann::json j = nlohmann::json::parse(in);
  in.close();
  j[key] = value;
  std::ofstream(path) << j.dump();
}

TEST(MinariTest, MetadataMismatchIsAnError) {
  const std::string dir = TempPath("minari_mismatch");
  const std::string meta = dir + "/data/metadata.json";
  fs::remove_all(dir);
  ASSERT_TRUE(SaveMinari(ElevenEpisodes(), dir).ok());
  EditMetadata(dir, "total_steps", 34);
  ExpectError(LoadMinari(dir).status(), meta, {"'total_steps'", "34", "33"});

  fs::remove_all(dir);
  ASSERT_TRUE(SaveMinari(ElevenEpisodes(), dir).ok());
  EditMetadata(dir, "total_episodes", 12);
  ExpectError(LoadMinari(dir).status(), meta, {"'total_episodes'", "12", "11"});

  fs::remove_all(dir);
  ASSERT_TRUE(SaveMinari(ElevenEpisodes(), dir).ok());
  EditMetadata(dir, "observation_space",
               R"({"type": "Dict", "subspaces": {"observation": {"type": "Box"}}})");
  ExpectError(LoadMinari(dir).status(), meta, {"'observation_space'", "only Box"});

  fs::remove_all(dir);
  ASSERT_TRUE(SaveMinari(ElevenEpisodes(), dir).ok());
  EditMetadata(dir, "observation_space", R"({"type": "Box", "shape": [5]})");
  ExpectError(LoadMinari(dir).status(), meta, {"'observation_space'", "5", "width 2"});
}

TEST(MinariTest, DictObservationsAreRefused) {
  const std::string dir = TempPath("minari_dict");
  fs::remove_all(dir);
  fs::create_directories(dir + "/data");
  const std::string path = dir + "/data/main_data.hdf5";
  {
    StatusOr<Hdf5File> f = Hdf5File::Create(path);
    ASSERT_TRUE(f.ok());
    ASSERT_TRUE(
        f->Write("episode_0/observations/observation", {3, 27}, std::vector<float>(81)).ok());
    ASSERT_TRUE(
        f->Write("episode_0/observations/desired_goal", {3, 2}, std::vector<float>(6)).ok());
    ASSERT_TRUE(f->Write("episode_0/actions", {2, 8}, std::vector<float>(16)).ok());
    ASSERT_TRUE(f->Close().ok());
  }
  ExpectError(LoadMinari(dir).status(), path, {"'episode_0/observations'", "only Box"});
  ExpectError(LoadHdf5Dataset(path, nullptr).status(), path, {"'episode_0/observations'"});
}

TEST(MinariTest, RaggedEpisodeAndWrongObservationCountNameTheKey) {
  const std::string dir = TempPath("minari_ragged");
  fs::remove_all(dir);
  MinariArrays m = ElevenEpisodes();
  ASSERT_TRUE(SaveMinari(m, dir).ok());
  const std::string path = dir + "/data/main_data.hdf5";
  // Rewrite episode 7 with 2 observations for 3 actions (neither T+1 nor T).
  {
    MinariArrays bad = m;
    bad.episodes[7].observations.resize(2 * 2);
    fs::remove_all(dir);
    ASSERT_TRUE(SaveMinari(bad, dir).ok());
  }
  ExpectError(LoadMinari(dir).status(), path, {"'episode_7/observations'", "T+1"});
  // SaveMinari refuses ragged episodes, so write this one by hand: 2 rewards for 3 actions.
  fs::remove_all(dir);
  fs::create_directories(dir + "/data");
  {
    StatusOr<Hdf5File> f = Hdf5File::Create(path);
    ASSERT_TRUE(f.ok());
    ASSERT_TRUE(f->Write("episode_0/observations", {4, 2}, std::vector<float>(8)).ok());
    ASSERT_TRUE(f->Write("episode_0/actions", {3, 1}, std::vector<float>(3)).ok());
    ASSERT_TRUE(f->Write("episode_0/rewards", {2}, std::vector<float>(2)).ok());
    ASSERT_TRUE(f->Write("episode_0/terminations", {3}, std::vector<float>(3)).ok());
    ASSERT_TRUE(f->Write("episode_0/truncations", {3}, std::vector<float>(3)).ok());
    ASSERT_TRUE(f->Close().ok());
  }
  ExpectError(LoadMinari(dir).status(), path, {"'episode_0/rewards'", "ragged"});
}

TEST(MinariTest, TaskDimsAreCheckedThroughTheGenericEntryPoint) {
  const std::string dir = TempPath("minari_task");
  fs::remove_all(dir);
  ASSERT_TRUE(SaveMinari(ElevenEpisodes(), dir).ok());
  StatusOr<tasks::TaskInfo> task = tasks::FindTask("antmaze-umaze-v2");
  ASSERT_TRUE(task.ok());
  const std::string path = dir + "/data/main_data.hdf5";
  ExpectError(LoadHdf5Dataset(path, &*task).status(), path, {"observations", "29"});
}

// ---------------------------------------------------------------------------------------------
// Corrupted and mismatched files: every message names the file and the key.

TEST(CorruptHdf5Test, NotAnHdf5File) {
  const std::string path = TempPath("plain.hdf5");
  std::ofstream(path) << "this is a CSV,not,HDF5\n";
  ExpectError(LoadHdf5Dataset(path, nullptr).status(), path, {"not an HDF5 file"});
}

TEST(CorruptHdf5Test, TruncatedFile) {
  const std::string good = TempPath("whole.hdf5");
  ASSERT_TRUE(SaveD4rlHdf5(Ramp(2000, 4, 2), good).ok());
  const std::string path = TempPath("cut.hdf5");
  fs::copy_file(good, path, fs::copy_options::overwrite_existing);
  fs::resize_file(path, fs::file_size(good) * 2 / 3);
  ExpectError(LoadHdf5Dataset(path, nullptr).status(), path, {"truncated"});
}

TEST(CorruptHdf5Test, MissingActions) {
  const std::string path = TempPath("no_actions.hdf5");
  {
    StatusOr<Hdf5File> f = Hdf5File::Create(path);
    ASSERT_TRUE(f.ok());
    ASSERT_TRUE(f->Write("observations", {3, 2}, std::vector<float>(6)).ok());
    ASSERT_TRUE(f->Write("rewards", {3}, std::vector<float>(3)).ok());
    ASSERT_TRUE(f->Write("terminals", {3}, std::vector<float>(3), Hdf5StoredType::kBool).ok());
    ASSERT_TRUE(f->Close().ok());
  }
  ExpectError(LoadHdf5Dataset(path, nullptr).status(), path, {"'actions'", "missing"});
}

// D4RL's required arrays (column_keys.h's kD4rlRequired and the raw terminals): a file without
// one is refused by the layout check, which names the layout and everything it needs.
TEST(CorruptHdf5Test, D4rlMissingRewardsOrTerminalsNamesTheLayout) {
  for (const std::string missing : {"rewards", "terminals"}) {
    const std::string path = TempPath("no_" + missing + ".hdf5");
    {
      StatusOr<Hdf5File> f = Hdf5File::Create(path);
      ASSERT_TRUE(f.ok());
      ASSERT_TRUE(f->Write("observations", {3, 2}, std::vector<float>(6)).ok());
      ASSERT_TRUE(f->Write("actions", {3, 1}, std::vector<float>(3)).ok());
      if (missing != "rewards") ASSERT_TRUE(f->Write("rewards", {3}, std::vector<float>(3)).ok());
      if (missing != "terminals") {
        ASSERT_TRUE(f->Write("terminals", {3}, std::vector<float>(3), Hdf5StoredType::kBool).ok());
      }
      ASSERT_TRUE(f->Close().ok());
    }
    ExpectError(LoadHdf5Dataset(path, nullptr).status(), path,
                {"'" + missing + "'", "is missing; a D4RL (d4rl_hdf5) file needs",
                 "observations, actions, rewards, terminals"});
  }
}

TEST(CorruptHdf5Test, RaggedLengths) {
  const std::string path = TempPath("ragged.hdf5");
  D4rlArrays a = Ramp(5, 2, 1);
  {
    StatusOr<Hdf5File> f = Hdf5File::Create(path);
    ASSERT_TRUE(f.ok());
    ASSERT_TRUE(f->Write("observations", {5, 2}, a.observations).ok());
    ASSERT_TRUE(f->Write("actions", {5, 1}, a.actions).ok());
    ASSERT_TRUE(f->Write("rewards", {4}, {0, 0, 0, 0}).ok());
    ASSERT_TRUE(f->Write("terminals", {5}, a.terminals).ok());
    ASSERT_TRUE(f->Close().ok());
  }
  ExpectError(LoadHdf5Dataset(path, nullptr).status(), path, {"'rewards'", "4 rows", "5"});
}

TEST(CorruptHdf5Test, NanInObservations) {
  D4rlArrays a = Ramp(5, 2, 1);
  a.observations[2 * 4 + 1] = std::nanf("");  // the last row: it would surface as next obs
  const std::string path = TempPath("nan.hdf5");
  ASSERT_TRUE(SaveD4rlHdf5(a, path).ok());
  ExpectError(LoadHdf5Dataset(path, nullptr).status(), path, {"'observations'", "row 4"});

  // The generic layout too, and Inf.
  Dataset d = SmallGeneric();
  d.next_observations[4] = INFINITY;
  const std::string generic = TempPath("inf_generic.hdf5");
  {
    StatusOr<Hdf5File> f = Hdf5File::Create(generic);
    ASSERT_TRUE(f.ok());
    ASSERT_TRUE(f->Write("observations", {4, 3}, d.observations).ok());
    ASSERT_TRUE(f->Write("actions", {4, 2}, d.actions).ok());
    ASSERT_TRUE(f->Write("rewards", {4}, d.rewards).ok());
    ASSERT_TRUE(f->Write("next_observations", {4, 3}, d.next_observations).ok());
    ASSERT_TRUE(f->Write("masks", {4}, d.masks).ok());
    ASSERT_TRUE(f->Close().ok());
  }
  ExpectError(LoadHdf5Dataset(generic, nullptr).status(), generic,
              {"'next_observations'", "row 1"});
}

TEST(CorruptHdf5Test, StringWhereFloatsExpected) {
  const std::string path = TempPath("string_rewards.hdf5");
  D4rlArrays a = Ramp(3, 2, 1);
  {
    StatusOr<Hdf5File> f = Hdf5File::Create(path);
    ASSERT_TRUE(f.ok());
    ASSERT_TRUE(f->Write("observations", {3, 2}, a.observations).ok());
    ASSERT_TRUE(f->Write("actions", {3, 1}, a.actions).ok());
    ASSERT_TRUE(f->WriteString("rewards", "0.0 1.0 2.0").ok());
    ASSERT_TRUE(f->Write("terminals", {3}, a.terminals).ok());
    ASSERT_TRUE(f->Close().ok());
  }
  ExpectError(LoadHdf5Dataset(path, nullptr).status(), path, {"'rewards'", "string"});
}

TEST(CorruptHdf5Test, WrongRank) {
  const std::string path = TempPath("flat_obs.hdf5");
  {
    StatusOr<Hdf5File> f = Hdf5File::Create(path);
    ASSERT_TRUE(f.ok());
    ASSERT_TRUE(f->Write("observations", {6}, std::vector<float>(6)).ok());
    ASSERT_TRUE(f->Write("actions", {6, 1}, std::vector<float>(6)).ok());
    ASSERT_TRUE(f->Write("rewards", {6, 2}, std::vector<float>(12)).ok());
    ASSERT_TRUE(f->Write("terminals", {6}, std::vector<float>(6)).ok());
    ASSERT_TRUE(f->Close().ok());
  }
  ExpectError(LoadHdf5Dataset(path, nullptr).status(), path,
              {"'observations'", "(6,)", "(N, obs_dim)"});
}

TEST(CorruptHdf5Test, WrongDimsForTheEnv) {
  StatusOr<tasks::TaskInfo> task = tasks::FindTask("antmaze-large-play-v2");
  ASSERT_TRUE(task.ok());
  const std::string path = TempPath("dims.hdf5");
  ASSERT_TRUE(SaveD4rlHdf5(Ramp(4, 27, 8), path).ok());
  ExpectError(LoadHdf5Dataset(path, &*task).status(), path,
              {"'observations'", "27", "obs_dim 29", "antmaze-large-play-v2"});
  ASSERT_TRUE(SaveD4rlHdf5(Ramp(4, 29, 6), path).ok());
  ExpectError(LoadHdf5Dataset(path, &*task).status(), path, {"'actions'", "6", "action_dim 8"});
  // The generic layout is checked against the env as well.
  Dataset d = SmallGeneric();
  const std::string generic = TempPath("dims_generic.hdf5");
  ASSERT_TRUE(SaveHdf5Dataset(d, generic).ok());
  ExpectError(LoadHdf5Dataset(generic, &*task).status(), generic, {"'observations'", "29"});
}

TEST(CorruptHdf5Test, GenericWithoutMasksOrTerminals) {
  const Dataset d = SmallGeneric();
  const std::string path = TempPath("generic_no_flags.hdf5");
  {
    StatusOr<Hdf5File> f = Hdf5File::Create(path);
    ASSERT_TRUE(f.ok());
    ASSERT_TRUE(f->Write("observations", {4, 3}, d.observations).ok());
    ASSERT_TRUE(f->Write("actions", {4, 2}, d.actions).ok());
    ASSERT_TRUE(f->Write("rewards", {4}, d.rewards).ok());
    ASSERT_TRUE(f->Write("next_observations", {4, 3}, d.next_observations).ok());
    ASSERT_TRUE(f->Close().ok());
  }
  ExpectError(LoadHdf5Dataset(path, nullptr).status(), path, {"'masks'", "terminals"});
}

}  // namespace
}  // namespace dfc::replay
