// The OGBench manipulation relabel in LoadNpzDataset: r = satisfied subtasks - subtasks and
// mask = 1 - all satisfied, judged on each row's own qpos and button_states (the state before the
// action), on small files written here: cube (no buttons), scene and puzzle (button_states as
// int64 like OGBench's generator, and as int32 / float32 / bool), and the errors for a missing or
// wrong-width qpos / button_states. Also SaveOgbenchNpz's button_states and dtypes.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "replay/datasets/npz.h"
#include "replay/datasets/npz_dataset.h"
#include "tests/replay/datasets/npz_fixtures.h"

namespace dfc::replay {
namespace {

using testing::ErrorMentions;
using testing::ScopedTempDir;

tasks::TaskInfo Task(const std::string& name) {
  StatusOr<tasks::TaskInfo> task = tasks::FindTask(name);
  EXPECT_TRUE(task.ok()) << task.status().message();
  return *task;
}

// One stored row: which cubes sit at the task's goal (the others 0.1 away in y), the button
// states, and the drawer / window at their goal or 0.1 off.
struct Row {
  std::vector<bool> cube_at_goal;
  std::vector<int> buttons;
  bool slides_at_goal = true;
};

// Episodes of the rows given (each list one episode; its last row is the terminal one, which the
// loader drops), with the dims of `task` and obs / actions / qvel of filler values.
OgbenchEpisodes Episodes(const tasks::TaskInfo& task, const std::vector<std::vector<Row>>& eps) {
  const tasks::ManipLayout& l = *task.manip;
  const tasks::ManipTask& goal = *task.manip_success->task;
  OgbenchEpisodes raw;
  raw.obs_dim = task.obs_dim;
  raw.action_dim = task.action_dim;
  raw.qpos_dim = task.qpos_dim;
  raw.qvel_dim = task.qvel_dim;
  raw.buttons = l.buttons;
  for (const std::vector<Row>& rows : eps) {
    for (std::size_t t = 0; t < rows.size(); ++t) {
      const Row& r = rows[t];
      std::vector<float> obs(raw.obs_dim, 0.25f), qpos(raw.qpos_dim, 0.3f);
      const std::vector<float> action(raw.action_dim, 0.5f), qvel(raw.qvel_dim, 0.f);
      for (int i = 0; i < l.cubes; ++i) {
        for (int k = 0; k < 3; ++k) qpos[l.CubeQpos(i) + k] = float(goal.cube_goal[i][k]);
        if (!r.cube_at_goal[i]) qpos[l.CubeQpos(i) + 1] += 0.1f;
      }
      if (l.drawer_and_window) {
        const float off = r.slides_at_goal ? 0.f : 0.1f;
        qpos[l.DrawerQpos()] = float(goal.drawer_goal) + off;
        qpos[l.WindowQpos()] = float(goal.window_goal) - off;
      }
      raw.Append(obs.data(), action.data(), qpos.data(), qvel.data(), t + 1 == rows.size());
      if (l.buttons > 0) raw.AppendButtonStates(r.buttons.data());
    }
  }
  return raw;
}

StatusOr<Dataset> SaveAndLoad(const ScopedTempDir& tmp, const OgbenchEpisodes& raw,
                              const tasks::TaskInfo& task) {
  const std::string path = tmp.path() + "/file.npz";
  DFC_RETURN_IF_ERROR(SaveOgbenchNpz(path, raw));
  return LoadNpzDataset(path, &task);
}

void ExpectLabels(const Dataset& d, const std::vector<float>& rewards,
                  const std::vector<float>& masks) {
  EXPECT_EQ(d.rewards, rewards);
  EXPECT_EQ(d.masks, masks);
}

TEST(ManipRelabelTest, CubeRewardCountsTheCubesAtTheGoalOnTheRowsOwnState) {
  const tasks::TaskInfo task = Task("cube-double-play-singletask-task1-v0");
  // Rows 0..3 are transitions; row 4 (at the goal) is the terminal row and is dropped. Judging on
  // the next row instead would give -2, -1, 0, 0; missing one cube, -1 never 0.
  const std::vector<Row> ep = {
      {{true, false}}, {{false, false}}, {{false, true}}, {{true, true}}, {{true, true}}};
  const ScopedTempDir tmp;
  StatusOr<Dataset> d = SaveAndLoad(tmp, Episodes(task, {ep}), task);
  ASSERT_TRUE(d.ok()) << d.status().message();
  EXPECT_EQ(d->obs_dim, 37);
  EXPECT_EQ(d->action_dim, 5);
  EXPECT_EQ(d->qpos_dim, 28);
  EXPECT_EQ(d->qvel_dim, 26);
  EXPECT_EQ(d->buttons, 0);
  ExpectLabels(*d, {-1, -2, -1, 0}, {1, 1, 1, 0});
  EXPECT_EQ(d->terminals, (std::vector<float>{0, 0, 0, 1}));
}

TEST(ManipRelabelTest, SceneCountsCubeButtonsDrawerAndWindowFromButtonStates) {
  const tasks::TaskInfo task = Task("scene-play-singletask-task3-v0");  // goal buttons [1, 1]
  const std::vector<Row> ep = {
      {{true}, {1, 1}, true},    // all 5
      {{true}, {0, 1}, true},    // one button off: -1
      {{false}, {0, 0}, false},  // nothing but none of 5: -5
      {{true}, {1, 0}, false},   // cube and button 0: -3
      {{true}, {1, 1}, true},    // terminal row, dropped
  };
  const ScopedTempDir tmp;
  StatusOr<Dataset> d = SaveAndLoad(tmp, Episodes(task, {ep}), task);
  ASSERT_TRUE(d.ok()) << d.status().message();
  EXPECT_EQ(d->obs_dim, 40);
  EXPECT_EQ(d->qpos_dim, 25);
  EXPECT_EQ(d->buttons, 2);
  ExpectLabels(*d, {0, -1, -5, -3}, {0, 1, 1, 1});
}

TEST(ManipRelabelTest, PuzzleCountsEveryButtonOverTwoEpisodes) {
  const tasks::TaskInfo task = Task("puzzle-3x3-play-singletask-v0");  // task 4: all 1
  EXPECT_EQ(task.task, 4);
  const std::vector<int> all(9, 1), checker = {0, 1, 0, 1, 0, 1, 0, 1, 0};
  std::vector<int> one_off = all;
  one_off[8] = 0;
  const std::vector<std::vector<Row>> eps = {{{{}, checker}, {{}, all}, {{}, all}},
                                             {{{}, one_off}, {{}, one_off}}};
  const ScopedTempDir tmp;
  StatusOr<Dataset> d = SaveAndLoad(tmp, Episodes(task, eps), task);
  ASSERT_TRUE(d.ok()) << d.status().message();
  EXPECT_EQ(d->obs_dim, 55);
  EXPECT_EQ(d->buttons, 9);
  ExpectLabels(*d, {-5, 0, -1}, {1, 0, 1});
  EXPECT_EQ(d->terminals, (std::vector<float>{0, 1, 1}));
}

// OGBench's files store int64; the reader takes any 0 / 1 dtype, as it does for the flags.
TEST(ManipRelabelTest, ButtonStatesOfOtherDtypesGiveTheSameLabels) {
  const tasks::TaskInfo task = Task("scene-noisy-singletask-task3-v0");
  const std::vector<Row> ep = {{{true}, {1, 1}}, {{true}, {0, 1}}, {{true}, {1, 0}}};
  const OgbenchEpisodes raw = Episodes(task, {ep});
  const std::int64_t n = raw.rows();
  const ScopedTempDir tmp;
  const std::string path = tmp.path() + "/scene.npz";
  std::vector<bool> terminals(raw.terminals.begin(), raw.terminals.end());
  std::vector<float> as_float(raw.button_states.begin(), raw.button_states.end());
  std::vector<bool> as_bool(raw.button_states.begin(), raw.button_states.end());
  NpyArray as_i32;
  as_i32.dtype = "<i4";
  as_i32.shape = {n, 2};
  for (std::int64_t v : raw.button_states) {
    const std::int32_t x = static_cast<std::int32_t>(v);
    const char* b = reinterpret_cast<const char*>(&x);
    as_i32.data.insert(as_i32.data.end(), b, b + 4);
  }
  for (const NpyArray& buttons : {MakeNpyF32(as_float, {n, 2}), MakeNpyBool(as_bool, {n, 2}),
                                  as_i32, MakeNpyI64(raw.button_states, {n, 2})}) {
    SCOPED_TRACE(buttons.dtype);
    ASSERT_TRUE(WriteNpz(path,
                         {{"observations", MakeNpyF32(raw.observations, {n, raw.obs_dim})},
                          {"actions", MakeNpyF32(raw.actions, {n, raw.action_dim})},
                          {"terminals", MakeNpyBool(terminals, {n})},
                          {"qpos", MakeNpyF32(raw.qpos, {n, raw.qpos_dim})},
                          {"qvel", MakeNpyF32(raw.qvel, {n, raw.qvel_dim})},
                          {"button_states", buttons}},
                         /*compress=*/true)
                    .ok());
    StatusOr<Dataset> d = LoadNpzDataset(path, &task);
    ASSERT_TRUE(d.ok()) << d.status().message();
    ExpectLabels(*d, {0, -1}, {0, 1});
  }
}

TEST(ManipRelabelTest, TheTaskComesFromOgbenchsFileNameToo) {
  // OGBench's own file names name the goal-conditioned dataset: its default task's rule (cube 2:
  // goal (.35, .1), (.5, .1)), as the mazes' dataset names take task1's.
  const tasks::TaskInfo task2 = Task("cube-double-play-singletask-task2-v0");
  const std::vector<Row> ep = {{{true, true}}, {{false, true}}, {{true, true}}};
  const ScopedTempDir tmp;
  for (const char* file : {"cube-double-play-v0.npz", "cube-double-play-v0-val.npz"}) {
    const std::string path = tmp.path() + "/" + file;
    ASSERT_TRUE(SaveOgbenchNpz(path, Episodes(task2, {ep})).ok());
    StatusOr<Dataset> d = LoadNpzDataset(path, nullptr);
    ASSERT_TRUE(d.ok()) << d.status().message();
    ExpectLabels(*d, {0, -1}, {0, 1});
  }
}

TEST(ManipRelabelTest, MissingOrWrongButtonStatesAreErrorsNamingTheKeyAndTheFix) {
  const tasks::TaskInfo task = Task("puzzle-4x4-play-singletask-task1-v0");
  const std::vector<Row> ep = {{{}, std::vector<int>(16, 1)}, {{}, std::vector<int>(16, 0)}};
  OgbenchEpisodes raw = Episodes(task, {ep});
  const ScopedTempDir tmp;
  const std::string path = tmp.path() + "/p.npz";

  OgbenchEpisodes none = raw;
  none.buttons = 0;
  none.button_states.clear();
  ASSERT_TRUE(SaveOgbenchNpz(path, none).ok());
  EXPECT_TRUE(ErrorMentions(LoadNpzDataset(path, &task).status(),
                            {"p.npz: key 'button_states': missing", "(N, 16)",
                             "dfc dataset generate --env puzzle-4x4-play-v0"}));

  // The 3x3 puzzle's 9 buttons under the 4x4's name (obs and qpos padded to the 4x4's dims).
  OgbenchEpisodes narrow = raw;
  narrow.buttons = 9;
  narrow.button_states.assign(raw.rows() * 9, 1);
  ASSERT_TRUE(SaveOgbenchNpz(path, narrow).ok());
  EXPECT_TRUE(ErrorMentions(LoadNpzDataset(path, &task).status(),
                            {"key 'button_states': has width 9", "16 buttons", "--env"}));

  OgbenchEpisodes not_flags = raw;
  not_flags.button_states[16 + 3] = 2;  // row 1, button 3
  ASSERT_TRUE(SaveOgbenchNpz(path, not_flags).ok());
  EXPECT_TRUE(ErrorMentions(LoadNpzDataset(path, &task).status(),
                            {"key 'button_states': value 2 at row 1", "expected 0 or 1"}));

  // A cube file needs none: its rule reads qpos only.
  const tasks::TaskInfo cube = Task("cube-single-noisy-singletask-task5-v0");
  ASSERT_TRUE(SaveOgbenchNpz(path, Episodes(cube, {{{{true}}, {{true}}}})).ok());
  EXPECT_TRUE(LoadNpzDataset(path, &cube).ok());
}

// An evaluation's trajectories (actor/rollout.h) store the env's own rewards and masks but no
// button states: those labels are kept. Without stored labels the file is refused (above).
TEST(ManipRelabelTest, ALabelledFileWithoutButtonStatesKeepsItsLabels) {
  const tasks::TaskInfo task = Task("puzzle-3x3-play-singletask-task2-v0");
  OgbenchEpisodes raw = Episodes(
      task,
      {{{{}, std::vector<int>(9, 1)}, {{}, std::vector<int>(9, 1)}, {{}, std::vector<int>(9, 1)}}});
  raw.buttons = 0;
  raw.button_states.clear();
  raw.rewards = {-2, 0, -1};
  raw.masks = {1, 0, 1};
  const ScopedTempDir tmp;
  StatusOr<Dataset> d = SaveAndLoad(tmp, raw, task);
  ASSERT_TRUE(d.ok()) << d.status().message();
  ExpectLabels(*d, {-2, 0}, {1, 0});
  EXPECT_EQ(d->buttons, 0);
  // With the states the rule wins over stored labels, as for the mazes: all 1 vs task2's goal
  // 011/111/111 is 8 of 9.
  raw = Episodes(
      task,
      {{{{}, std::vector<int>(9, 1)}, {{}, std::vector<int>(9, 1)}, {{}, std::vector<int>(9, 1)}}});
  raw.rewards = {-2, 0, -1};
  raw.masks = {1, 0, 1};
  d = SaveAndLoad(tmp, raw, task);
  ASSERT_TRUE(d.ok()) << d.status().message();
  ExpectLabels(*d, {-1, -1}, {1, 1});
}

TEST(ManipRelabelTest, MissingOrWrongWidthQposIsAnErrorNamingTheKey) {
  const tasks::TaskInfo task = Task("scene-play-singletask-task1-v0");
  const std::vector<Row> ep = {{{true}, {1, 1}}, {{true}, {1, 1}}};
  const OgbenchEpisodes raw = Episodes(task, {ep});
  const ScopedTempDir tmp;
  const std::string path = tmp.path() + "/s.npz";

  OgbenchEpisodes no_qpos = raw;
  no_qpos.qpos_dim = 0;
  no_qpos.qpos.clear();
  ASSERT_TRUE(SaveOgbenchNpz(path, no_qpos).ok());
  EXPECT_TRUE(ErrorMentions(LoadNpzDataset(path, &task).status(),
                            {"key 'qpos': missing", "scene-play-singletask-task1-v0",
                             "dfc dataset generate --env scene-play-v0"}));

  OgbenchEpisodes wide = raw;  // a cube-single qpos (21) under the scene's name (25)
  wide.qpos_dim = 21;
  wide.qpos.resize(raw.rows() * 21);
  ASSERT_TRUE(SaveOgbenchNpz(path, wide).ok());
  EXPECT_TRUE(ErrorMentions(LoadNpzDataset(path, &task).status(),
                            {"key 'qpos': has width 21", "qpos_dim 25", "different env"}));
}

TEST(ManipRelabelTest, SaveOgbenchNpzStoresButtonStatesAsInt64AfterTheStateColumns) {
  const tasks::TaskInfo task = Task("scene-play-singletask-task2-v0");
  const std::vector<Row> ep = {{{true}, {1, 0}}, {{true}, {0, 1}}, {{true}, {1, 1}}};
  const OgbenchEpisodes raw = Episodes(task, {ep});
  const ScopedTempDir tmp;
  const std::string path = tmp.path() + "/scene.npz";
  ASSERT_TRUE(SaveOgbenchNpz(path, raw).ok());
  StatusOr<NpzReader> reader = NpzReader::Open(path);
  ASSERT_TRUE(reader.ok());
  // OGBench's generator's key order and dtypes.
  EXPECT_EQ(reader->keys(), (std::vector<std::string>{"observations", "actions", "terminals",
                                                      "qpos", "qvel", "button_states"}));
  const std::vector<std::pair<std::string, std::string>> dtypes = {
      {"observations", "<f4"}, {"actions", "<f4"}, {"terminals", "|b1"},
      {"qpos", "<f4"},         {"qvel", "<f4"},    {"button_states", "<i8"}};
  for (const auto& [key, dtype] : dtypes) {
    StatusOr<NpyArray> a = reader->Read(key);
    ASSERT_TRUE(a.ok()) << key;
    EXPECT_EQ(a->dtype, dtype) << key;
  }
  StatusOr<NpyArray> b = reader->Read("button_states");
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(b->shape, (std::vector<std::int64_t>{3, 2}));
  std::vector<std::int64_t> values(6);
  std::memcpy(values.data(), b->data.data(), 6 * sizeof(std::int64_t));
  EXPECT_EQ(values, (std::vector<std::int64_t>{1, 0, 0, 1, 1, 1}));

  OgbenchEpisodes short_buttons = raw;  // one AppendButtonStates missed
  short_buttons.button_states.resize(4);
  EXPECT_TRUE(ErrorMentions(
      SaveOgbenchNpz(path, short_buttons),
      {"key 'button_states' has 4 values, expected 3 rows x 2 buttons", "AppendButtonStates"}));
  OgbenchEpisodes unset = raw;
  unset.buttons = 0;
  EXPECT_TRUE(ErrorMentions(SaveOgbenchNpz(path, unset), {"buttons is 0"}));
}

}  // namespace
}  // namespace dfc::replay
