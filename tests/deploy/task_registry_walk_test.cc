// Walks the task registry (common/tasks/task_registry.h) and checks each row's claims against the
// code that acts on them, by the row's example name:
//   load:     a tiny fixture in the family's file format (OGBench npz, D4RL HDF5) loads with
//             `--env` = the name, with the dims the registry gives and the relabel rule it names
//             (the goal row of an xy-success task gets reward 0 and mask 0, the others -1 / 1; a
//             manipulation task's: 0 / 0, then -subtasks / 1);
//   simulate: actor::MakeEnv builds it with the registry's dims and episode length, and it
//             resets and steps; a row that claims no simulation is refused with its reason;
//   generate: `dfc dataset generate` writes 2 episodes x 5 steps that load back as the task's;
//             a row that claims no generation is refused (exit 2) with its reason.
// Real MuJoCo, the real binary, the shipped walker for the ants; tiny sizes (seconds in all).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "actor/envs/registry.h"
#include "common/tasks/task_registry.h"
#include "common/tasks/task_table.h"
#include "replay/datasets/hdf5_dataset.h"
#include "replay/datasets/load.h"
#include "replay/datasets/npz_dataset.h"
#include "tests/support/run_dfc.h"
#include "tests/support/temp_dir.h"

namespace dfc::tasks {
namespace {

using dfc::testing::CommandResult;
using dfc::testing::RunCommand;

TaskInfo Info(const TaskKind& kind) {
  StatusOr<TaskInfo> info = FindTask(kind.example);
  EXPECT_TRUE(info.ok()) << info.status().message();
  return info.ok() ? *info : TaskInfo{};
}

// The xy that row `row` of a fixture stands at: the goal for row 0, 10 away for the others.
std::array<float, 2> FixtureXy(const TaskInfo& info, int row) {
  const std::array<double, 2> goal = info.success ? info.success->goal : std::array<double, 2>{};
  const double off = row == 0 ? 0.0 : 10.0;
  return {static_cast<float>(goal[0] + off), static_cast<float>(goal[1])};
}

constexpr int kFixtureRows = 4;

// One manipulation episode of kFixtureRows rows of the task's dims: row 0 with every object at
// the task's goal, the others with every object off it (cubes 0.1 away, buttons flipped, the
// drawer and window 0.1 off).
std::string WriteManipFixture(const TaskInfo& info, const dfc::testing::ScopedTempDir& dir) {
  const ManipLayout& l = *info.manip;
  const ManipTask& goal = *info.manip_success->task;
  replay::OgbenchEpisodes raw;
  raw.obs_dim = info.obs_dim;
  raw.action_dim = info.action_dim;
  raw.qpos_dim = info.qpos_dim;
  raw.qvel_dim = info.qvel_dim;
  raw.buttons = l.buttons;
  for (int r = 0; r < kFixtureRows; ++r) {
    const float off = r == 0 ? 0.f : 0.1f;
    std::vector<float> obs(info.obs_dim, 0.f), qpos(info.qpos_dim, 0.f);
    const std::vector<float> action(info.action_dim, 0.1f), qvel(info.qvel_dim, 0.f);
    for (int i = 0; i < l.cubes; ++i) {
      for (int k = 0; k < 3; ++k) qpos[l.CubeQpos(i) + k] = float(goal.cube_goal[i][k]);
      qpos[l.CubeQpos(i) + 1] += off;
    }
    if (l.drawer_and_window) {
      qpos[l.DrawerQpos()] = float(goal.drawer_goal) + off;
      qpos[l.WindowQpos()] = float(goal.window_goal) - off;
    }
    std::vector<int> buttons(goal.button_goal);
    if (r > 0) {
      for (int& b : buttons) b = 1 - b;
    }
    raw.Append(obs.data(), action.data(), qpos.data(), qvel.data(), r + 1 == kFixtureRows);
    if (l.buttons > 0) raw.AppendButtonStates(buttons.data());
  }
  const std::string path = dir.File("fixture.npz");
  EXPECT_TRUE(replay::SaveOgbenchNpz(path, raw).ok());
  return path;
}

// One episode of kFixtureRows rows of the task's dims, xy at FixtureXy in qpos[0:2] (and obs).
std::string WriteFixture(const TaskInfo& info, const dfc::testing::ScopedTempDir& dir) {
  if (info.family == Family::kOgbenchManip) return WriteManipFixture(info, dir);
  if (info.family == Family::kOgbenchMaze) {
    replay::OgbenchEpisodes raw;
    raw.obs_dim = info.obs_dim;
    raw.action_dim = info.action_dim;
    raw.qpos_dim = info.qpos_dim;
    raw.qvel_dim = info.qvel_dim;
    for (int r = 0; r < kFixtureRows; ++r) {
      std::vector<float> obs(info.obs_dim, 0.f), qpos(info.qpos_dim, 0.f);
      const std::vector<float> action(info.action_dim, 0.1f), qvel(info.qvel_dim, 0.f);
      const auto xy = FixtureXy(info, r);
      obs[0] = qpos[0] = xy[0];
      obs[1] = qpos[1] = xy[1];
      raw.Append(obs.data(), action.data(), qpos.data(), qvel.data(), r + 1 == kFixtureRows);
    }
    if (info.kind->relabel == Relabel::kNone) {  // stored rewards (risky): one penalty on row 1
      raw.rewards = {-1, -51, -1, -1};
      raw.masks = {1, 1, 1, 1};
    }
    const std::string path = dir.File("fixture.npz");
    EXPECT_TRUE(replay::SaveOgbenchNpz(path, raw).ok());
    return path;
  }
  replay::D4rlArrays a;
  a.obs_dim = info.obs_dim;
  a.action_dim = info.action_dim;
  for (int r = 0; r < kFixtureRows; ++r) {
    for (int j = 0; j < info.obs_dim; ++j) a.observations.push_back(0.01f * (r + j));
    for (int j = 0; j < info.action_dim; ++j) a.actions.push_back(0.1f);
    a.rewards.push_back(r == 0 ? 1.f : 0.f);
    a.terminals.push_back(0);
  }
  const std::string path = dir.File("fixture.hdf5");
  EXPECT_TRUE(replay::SaveD4rlHdf5(a, path).ok());
  return path;
}

TEST(TaskRegistryWalkTest, EveryRowLoadsAFixtureWithItsDimsAndRelabelRule) {
  for (const TaskKind& kind : TaskKinds()) {
    SCOPED_TRACE(kind.example);
    const TaskInfo info = Info(kind);
    dfc::testing::ScopedTempDir dir;
    const std::string path = WriteFixture(info, dir);
    StatusOr<replay::Dataset> d = replay::LoadDataset(path, kind.example);
    ASSERT_EQ(d.ok(), kind.load) << (d.ok() ? "" : d.status().message());
    if (!kind.load) continue;
    EXPECT_EQ(d->obs_dim, info.obs_dim);
    EXPECT_EQ(d->action_dim, info.action_dim);
    ASSERT_GE(d->size(), 2);
    if (kind.relabel == Relabel::kMazeXySuccess) {
      // Relabelled from qpos (success judged on the row's own state): the goal row succeeds.
      EXPECT_EQ(d->rewards[0], 0.f);
      EXPECT_EQ(d->masks[0], 0.f);
      EXPECT_EQ(d->rewards[1], -1.f);
      EXPECT_EQ(d->masks[1], 1.f);
    } else if (kind.relabel == Relabel::kManipSubtasks) {
      // Every subtask met on the goal row, none on the others: r = 0 / mask 0, then -subtasks.
      EXPECT_EQ(d->rewards[0], 0.f);
      EXPECT_EQ(d->masks[0], 0.f);
      EXPECT_EQ(d->rewards[1], -static_cast<float>(info.manip->subtasks()));
      EXPECT_EQ(d->masks[1], 1.f);
    } else if (info.family == Family::kOgbenchMaze) {
      EXPECT_EQ(d->rewards[1], -51.f);  // stored, not relabelled
    } else if (info.family == Family::kD4rlAntmaze) {
      EXPECT_EQ(d->rewards[0], 0.f);  // D4RL antmaze: r - 1
      EXPECT_EQ(d->rewards[1], -1.f);
    } else {
      EXPECT_EQ(d->rewards[0], 1.f);  // as stored
      EXPECT_EQ(d->rewards[1], 0.f);
    }
  }
}

TEST(TaskRegistryWalkTest, EveryRowDfcSimulatesStepsAndTheOthersAreRefusedWithTheirReason) {
  for (const TaskKind& kind : TaskKinds()) {
    SCOPED_TRACE(kind.example);
    const TaskInfo info = Info(kind);
    StatusOr<std::unique_ptr<actor::Env>> env = actor::MakeEnv(kind.example);
    ASSERT_EQ(env.ok(), kind.simulate) << (env.ok() ? "" : env.status().message());
    if (!kind.simulate) {
      const std::string& m = env.status().message();
      EXPECT_NE(m.find("does not simulate"), std::string::npos) << m;
      EXPECT_NE(m.find(kind.not_simulated), std::string::npos) << m;
      EXPECT_NE(m.find("ant-xy-v0"), std::string::npos) << m;  // the simulated rows are listed
      // The specs the generators and plots take refuse it too, not only MakeEnv.
      EXPECT_FALSE(actor::FindAntMazeSpec(kind.example).ok());
      EXPECT_FALSE(actor::FindMazeSpec(kind.example).ok());
      continue;
    }
    const actor::EnvSpec& spec = (*env)->spec();
    EXPECT_EQ(spec.obs_dim, info.obs_dim);
    EXPECT_EQ(spec.action_dim, info.action_dim);
    EXPECT_EQ(spec.qpos_dim, info.qpos_dim);
    EXPECT_EQ(spec.qvel_dim, info.qvel_dim);
    EXPECT_EQ(spec.max_episode_steps, info.max_episode_steps);
    std::vector<float> obs(spec.obs_dim), action(spec.action_dim, 0.5f);
    (*env)->Reset(7, obs.data());
    for (int t = 0; t < 3; ++t) {
      const actor::StepResult r = (*env)->Step(action.data(), obs.data());
      EXPECT_TRUE(std::isfinite(r.reward));
      for (float v : obs) ASSERT_TRUE(std::isfinite(v));
      if (r.terminated || r.truncated) break;
    }
    EXPECT_GE((*env)->episode_step(), 1);
  }
}

TEST(TaskRegistryWalkTest, EveryRowDfcGeneratesWritesATinyDatasetAndTheOthersAreRefused) {
  for (const TaskKind& kind : TaskKinds()) {
    SCOPED_TRACE(kind.example);
    const TaskInfo info = Info(kind);
    dfc::testing::ScopedTempDir dir;
    const std::string out = dir.File(
        kind.example + (info.family == Family::kOgbenchMaze || info.family == Family::kOgbenchManip
                            ? ".npz"
                            : ".hdf5"));
    const CommandResult gen =
        RunCommand(DFC_BINARY, "dataset generate --env " + kind.example +
                                   " --episodes 2 --episode-steps 5 --threads 1 --out " + out);
    if (!kind.generate) {
      EXPECT_EQ(gen.exit_code, 2) << gen.output;
      EXPECT_NE(gen.output.find("does not generate data for"), std::string::npos) << gen.output;
      EXPECT_NE(gen.output.find(kind.not_generated), std::string::npos) << gen.output;
      continue;
    }
    ASSERT_EQ(gen.exit_code, 0) << gen.output;
    StatusOr<replay::Dataset> d = replay::LoadDataset(out, kind.example);
    ASSERT_TRUE(d.ok()) << d.status().message();
    EXPECT_EQ(d->obs_dim, info.obs_dim);
    EXPECT_EQ(d->action_dim, info.action_dim);
    EXPECT_GT(d->size(), 0);
  }
}

// `dfc tasks --markdown` is the registry's table, and `dfc tasks` names every row.
TEST(TaskRegistryWalkTest, TheTasksCommandPrintsTheRegistry) {
  const CommandResult md = RunCommand(DFC_BINARY, "tasks --markdown");
  ASSERT_EQ(md.exit_code, 0) << md.output;
  EXPECT_EQ(md.stdout_text, TaskTableMarkdown());
  const CommandResult text = RunCommand(DFC_BINARY, "tasks");
  ASSERT_EQ(text.exit_code, 0) << text.output;
  for (const TaskKind& kind : TaskKinds()) {
    EXPECT_NE(text.stdout_text.find(kind.pattern + "\n"), std::string::npos) << kind.pattern;
  }
}

}  // namespace
}  // namespace dfc::tasks
