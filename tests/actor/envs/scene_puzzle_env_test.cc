// The scene and puzzle envs (actor/envs/scene_env.h, puzzle_env.h) with the full robot: dims,
// the reset state of every task, the singletask reward and success with OGBench's pre-step
// timing, the arm pressing buttons (the lights-out toggle, the window lock), a locked drawer
// under a 2 s push of the arm, the cube guard, the data-collection targets' weights, and no
// allocation in Reset and Step (docs/tasks.md, "The manipulation objects").
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "actor/envs/manip_mjcf.h"
#include "actor/envs/manip_objects_mjcf.h"
#include "actor/envs/manip_robot_mjcf.h"
#include "actor/envs/puzzle_env.h"
#include "actor/envs/registry.h"
#include "actor/envs/scene_env.h"
#include "common/tasks/lights_out.h"
#include "common/tasks/manip_tasks.h"
#include "tests/support/alloc_counter.h"

namespace dfc::actor {
namespace {

const tasks::ManipLayout& Layout(const std::string& scene) {
  const tasks::ManipLayout* l = tasks::FindManipLayout(scene);
  DFC_CHECK(l != nullptr) << scene;
  return *l;
}

SharedModel Model(const std::string& scene) {
  auto m = CompileMjcf(ManipMjcf(Layout(scene), ManipObjectsMjcf(Layout(scene))), scene);
  DFC_CHECK(m.ok()) << m.status().message();
  return *m;
}

SharedModel ArmModel() {
  static const SharedModel arm = [] {
    auto m = CompileMjcf(Ur5eArmMjcf(), "ur5e");
    DFC_CHECK(m.ok()) << m.status().message();
    return *m;
  }();
  return arm;
}

ManipEnvConfig Config(const std::string& scene, int task) {
  ManipEnvConfig c;
  c.name = scene + "-play-singletask-task" + std::to_string(task) + "-v0";
  c.layout = &Layout(scene);
  c.task = task;
  static std::vector<std::pair<std::string, SharedModel>> cache;
  auto it =
      std::find_if(cache.begin(), cache.end(), [&](const auto& e) { return e.first == scene; });
  if (it == cache.end()) {
    cache.emplace_back(scene, Model(scene));
    it = cache.end() - 1;
  }
  c.model = it->second;
  c.arm_model = ArmModel();
  return c;
}

std::unique_ptr<SceneEnv> Scene(int task) {
  return std::make_unique<SceneEnv>(Config("scene", task));
}
std::unique_ptr<PuzzleEnv> Puzzle(const std::string& scene, int task) {
  return std::make_unique<PuzzleEnv>(Config(scene, task));
}

// A P-controller on the pinch (OGBench's action scale 0.05 m per step): toward `target` with the
// gripper command `grip`, `steps` env steps. Returns the last result.
StepResult Drive(ManipEnv* env, const Vec3& target, double grip, int steps, std::vector<float>* obs,
                 std::vector<StepResult>* log = nullptr) {
  StepResult r;
  for (int s = 0; s < steps; ++s) {
    const Vec3 p = env->info().pinch_pos;
    float a[5];
    for (int k = 0; k < 3; ++k) {
      a[k] = static_cast<float>(std::clamp((target[k] - p[k]) / 0.05, -1.0, 1.0));
    }
    a[3] = 0;
    a[4] = static_cast<float>(grip);
    r = env->Step(a, obs->data());
    if (log != nullptr) log->push_back(r);
    if (r.terminated || r.truncated) break;
  }
  return r;
}

// Puts the arm with the pinch at `pos`, gripper down, yaw 0 (the reset's IK from home), at rest.
void PlaceArm(ManipEnv* env, const Vec3& pos) {
  double q[6];
  env->controller().SolvePinchPose(pos, 0, q);
  mjData* d = env->data();
  for (int j = 0; j < 6; ++j) {
    d->qpos[j] = q[j];
    d->qvel[j] = 0;
  }
  mj_forward(env->model(), d);
}

// Presses a button with the closed gripper the way the play oracle does: above the top site,
// down to 0.025 below it, up again.
void PressWithArm(ManipEnv* env, const Vec3& top, std::vector<float>* obs) {
  Drive(env, {top[0], top[1], top[2] + 0.06}, 1, 12, obs);
  Drive(env, {top[0], top[1], top[2] - 0.025}, 1, 10, obs);
  Drive(env, {top[0], top[1], top[2] + 0.06}, 1, 10, obs);
}

// --- scene ---

TEST(SceneEnvTest, DimsAndEveryTasksResetState) {
  for (int t = 1; t <= 5; ++t) {
    auto env = Scene(t);
    const auto& l = env->layout();
    EXPECT_EQ(env->spec().obs_dim, 40);
    EXPECT_EQ(env->spec().qpos_dim, 25);
    EXPECT_EQ(env->spec().qvel_dim, 24);
    EXPECT_EQ(env->spec().max_episode_steps, 750);
    const tasks::ManipTask& task = tasks::ManipTaskOf(l, t);
    std::vector<float> obs(40);
    for (std::uint64_t seed : {1u, 2u, 3u}) {
      env->Reset(seed, obs.data());
      const double* q = env->data()->qpos;
      EXPECT_LE(std::abs(q[14] - task.cube_init[0][0]), 0.01 + 1e-12) << "task " << t;
      EXPECT_LE(std::abs(q[15] - task.cube_init[0][1]), 0.01 + 1e-12);
      EXPECT_DOUBLE_EQ(q[16], task.cube_init[0][2]);
      const double drawer = q[23], window = q[24];
      EXPECT_LE(std::abs(drawer - task.drawer_init), 0.01 + 1e-12);
      EXPECT_LE(std::abs(window - task.window_init), 0.01 + 1e-12);
      EXPECT_GE(drawer, -0.16);
      EXPECT_LE(drawer, 0);
      EXPECT_GE(window, 0);
      EXPECT_LE(window, 0.2);
      std::int64_t states[2];
      env->GetButtonStates(states);
      for (int i = 0; i < 2; ++i) {
        EXPECT_EQ(states[i], task.button_init[i]) << "task " << t << " button " << i;
        EXPECT_EQ(env->info().button_state[i], task.button_init[i]);
        // obs: the one-hot state of button i at 19 + 9 + 4 i.
        EXPECT_EQ(obs[28 + 4 * i + 0], task.button_init[i] == 0 ? 1.0f : 0.0f);
        EXPECT_EQ(obs[28 + 4 * i + 1], task.button_init[i] == 0 ? 0.0f : 1.0f);
      }
      EXPECT_EQ(env->drawer_damping(), task.button_init[0] == 0 ? 1e6 : 2.0) << "task " << t;
      EXPECT_EQ(env->window_damping(), task.button_init[1] == 0 ? 1e6 : 2.0) << "task " << t;
      EXPECT_FLOAT_EQ(obs[36], static_cast<float>(drawer * 18));
      EXPECT_FLOAT_EQ(obs[38], static_cast<float>(window * 15));
      EXPECT_FLOAT_EQ(obs[19], static_cast<float>((q[14] - 0.425) * 10));
      // The goal's target sites: the drawer's at y -0.24 - goal, the window's at x 0.286 + goal.
      EXPECT_NEAR(env->info().target_drawer_handle[1], -0.24 - task.drawer_goal, 1e-3);
      EXPECT_NEAR(env->info().target_window_handle[0], 0.286 + task.window_goal, 1e-6);
      EXPECT_EQ(env->episode_step(), 0);
    }
  }
}

TEST(SceneEnvTest, RewardAndSuccessAreJudgedBeforeTheAction) {
  // Task 2 (unlock_and_lock): the cube and the buttons already match; the drawer (open) and the
  // window (open) do not: 3 of 5 subtasks.
  auto env = Scene(2);
  std::vector<float> obs(40);
  env->Reset(7, obs.data());
  const float zero[5] = {0, 0, 0, 0, 0};
  StepResult r = env->Step(zero, obs.data());
  EXPECT_FLOAT_EQ(r.reward, -2);
  EXPECT_FALSE(r.success);
  EXPECT_FALSE(r.terminated);
  // Put the drawer and window at the goal (closed) by hand: the next step's reward sees it (it
  // is judged on the state before that step's action), its success flag does not yet (it is the
  // one the previous step left); the step after terminates.
  env->data()->qpos[23] = 0;
  env->data()->qpos[24] = 0;
  mj_forward(env->model(), env->data());
  r = env->Step(zero, obs.data());
  EXPECT_FLOAT_EQ(r.reward, 0);
  EXPECT_FALSE(r.success);
  EXPECT_FALSE(r.terminated);
  r = env->Step(zero, obs.data());
  EXPECT_FLOAT_EQ(r.reward, 0);
  EXPECT_TRUE(r.success);
  EXPECT_TRUE(r.terminated);
}

TEST(SceneEnvTest, ALockedDrawerHoldsUnderA2sPushOfTheArmAndAnUnlockedOneMoves) {
  // Task 2 starts with button 0 in state 0 (drawer locked), task 3 with state 1 (unlocked).
  for (int t : {2, 3}) {
    auto env = Scene(t);
    std::vector<float> obs(40);
    env->Reset(3, obs.data());
    const bool locked = t == 2;
    ASSERT_EQ(env->drawer_damping(), locked ? 1e6 : 2.0);
    // The drawer half open (handle bar at world y ~ -0.18), the closed gripper in front of it
    // (+y side, the bar's height), then 40 steps (2 s) pushing it shut (towards -y).
    env->data()->qpos[23] = -0.08;
    mj_forward(env->model(), env->data());
    PlaceArm(env.get(), {0.33, -0.12, 0.08});
    Drive(env.get(), {0.33, -0.12, 0.08}, 1, 6, &obs);  // settle, close the gripper
    const double before = env->data()->qpos[23];
    Drive(env.get(), {0.33, -0.35, 0.08}, 1, 40, &obs);
    const double moved = env->data()->qpos[23] - before;
    if (locked) {
      EXPECT_LT(std::abs(moved), 1e-3) << "locked drawer moved " << moved;
    } else {
      EXPECT_GT(moved, 0.05) << "unlocked drawer moved only " << moved;
    }
  }
}

TEST(SceneEnvTest, TheArmPressingButton1TogglesTheWindowLock) {
  auto env = Scene(4);  // buttons [0, 0]: both locked
  std::vector<float> obs(40);
  env->Reset(5, obs.data());
  ASSERT_EQ(env->window_damping(), 1e6);
  const Vec3 top = env->info().button_top[1];
  EXPECT_NEAR(top[2], 0.1212, 1e-4);
  PlaceArm(env.get(), {top[0], top[1], top[2] + 0.08});
  PressWithArm(env.get(), top, &obs);
  std::int64_t s[2];
  env->GetButtonStates(s);
  EXPECT_EQ(s[0], 0);
  EXPECT_EQ(s[1], 1);
  EXPECT_EQ(env->window_damping(), 2.0);
  EXPECT_EQ(env->drawer_damping(), 1e6);
  EXPECT_EQ(obs[32 + 1], 1.0f);  // button 1's one-hot
  // And again, step by step: the datasets' button_states are the pre-step ones, so in the step
  // whose press toggles the button, the previous states still hold the old value.
  Drive(env.get(), {top[0], top[1], top[2] + 0.06}, 1, 12, &obs);
  int toggles = 0;
  for (int k = 0; k < 10; ++k) {
    std::int64_t before[2], prev[2];
    env->GetButtonStates(before);
    Drive(env.get(), {top[0], top[1], top[2] - 0.025}, 1, 1, &obs);
    env->GetPrevButtonStates(prev);
    env->GetButtonStates(s);
    EXPECT_EQ(prev[1], before[1]);
    if (s[1] != before[1]) ++toggles;
  }
  EXPECT_EQ(toggles, 1);
  EXPECT_EQ(s[1], 0);
  EXPECT_EQ(env->window_damping(), 1e6);
}

TEST(SceneEnvTest, ACubeThatLeavesTheWorkspaceIsPutBackInTaskMode) {
  auto env = Scene(1);
  std::vector<float> obs(40);
  env->Reset(11, obs.data());
  env->data()->qpos[14] = 1.0;  // 0.4 m beyond the workspace's x 0.6
  env->data()->qpos[16] = 0.3;
  mj_forward(env->model(), env->data());
  const float zero[5] = {0, 0, 0, 0, 0};
  env->Step(zero, obs.data());
  const double* c = env->data()->qpos + 14;
  EXPECT_GE(c[0], kSceneXyLo[0] - 0.01);
  EXPECT_LE(c[0], kSceneXyHi[0] + 0.01);
  EXPECT_GE(c[1], kSceneXyLo[1] - 0.01);
  EXPECT_LE(c[1], kSceneXyHi[1] + 0.01);
  EXPECT_LT(c[2], 0.03);
}

TEST(SceneEnvTest, CollectionTargetsFollowOgbenchsWeightsAndRules) {
  auto env = Scene(1);
  std::vector<float> obs(40);
  // Find a seed whose collection reset has both buttons at 0 (weights 1, 1, 0.25, 0.25) and the
  // cube outside the drawer.
  std::uint64_t seed = 0;
  std::int64_t s[2] = {1, 1};
  while (s[0] != 0 || s[1] != 0) {
    env->ResetForCollection(++seed, obs.data());
    env->GetButtonStates(s);
  }
  ASSERT_FALSE(env->InDrawer(env->info().cube_pos[0]));
  EXPECT_EQ(env->drawer_damping(), 1e6);
  const double cx = env->info().cube_pos[0][0], cy = env->info().cube_pos[0][1];
  EXPECT_GE(cx, 0.3);
  EXPECT_LE(cx, 0.45);
  EXPECT_GE(cy, -0.07);
  EXPECT_LE(cy, 0.18);
  const double drawer_q = env->info().drawer_q, window_q = env->info().window_q;
  std::array<int, 4> count{};
  const int n = 4000;  // fixed seed; binomial sd <= 0.008, tolerance 0.03
  for (int k = 0; k < n; ++k) {
    env->SetNewTarget(0.5);
    const ManipInfo& info = env->info();
    ++count[static_cast<int>(info.target)];
    switch (info.target) {
      case ManipTarget::kCube:
        if (drawer_q >= -0.12) EXPECT_DOUBLE_EQ(info.target_cube_pos[2], 0.02);
        break;
      case ManipTarget::kButton:
        EXPECT_EQ(info.target_button_state, 1 - s[info.target_button]);
        break;
      case ManipTarget::kDrawer:
        EXPECT_EQ(info.target_drawer_q, drawer_q >= -0.08 ? -0.16 : 0.0);
        EXPECT_NEAR(info.target_drawer_handle[1], -0.24 - info.target_drawer_q, 1e-3);
        break;
      case ManipTarget::kWindow:
        EXPECT_EQ(info.target_window_q, window_q <= 0.1 ? 0.2 : 0.0);
        EXPECT_NEAR(info.target_window_handle[0], 0.286 + info.target_window_q, 1e-6);
        break;
    }
  }
  const double expect[4] = {0.4, 0.4, 0.1, 0.1};
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(static_cast<double>(count[k]) / n, expect[k], 0.03) << "kind " << k;
  }

  // A cube in the drawer is no target: the cube's weight drops to 0. The drawer's box spans
  // y_handle - 0.27 .. y_handle - 0.07.
  env->data()->qpos[14] = kDrawerCenter[0];
  env->data()->qpos[15] = env->info().drawer_handle[1] - 0.17;
  env->data()->qpos[16] = 0.066;
  mj_forward(env->model(), env->data());
  ASSERT_TRUE(env->InDrawer({env->data()->qpos[14], env->data()->qpos[15], 0.066}));
  for (int k = 0; k < 200; ++k) {
    env->SetNewTarget(0.5);
    EXPECT_NE(env->info().target, ManipTarget::kCube);
  }
}

// Scene and puzzle end every step with mj_forward (OGBench's post_step does), so the pinch pose
// in info and obs is that of the state after the step, exactly; the cube envs' is a substep old.
TEST(SceneEnvTest, KinematicsAreFreshAfterAStep) {
  auto scene = Scene(1);
  auto puzzle = Puzzle("puzzle-3x3", 2);
  for (ManipEnv* env :
       {static_cast<ManipEnv*>(scene.get()), static_cast<ManipEnv*>(puzzle.get())}) {
    std::vector<float> obs(env->spec().obs_dim);
    env->Reset(5, obs.data());
    const float a[5] = {1, -1, 0.5f, 1, 0};  // fast, so a stale pose would differ
    env->Step(a, obs.data());
    DataPtr fresh = MakeData(env->model());
    mjData* d = fresh.get();
    for (int i = 0; i < env->model()->nq; ++i) d->qpos[i] = env->data()->qpos[i];
    for (int i = 0; i < env->model()->nmocap * 3; ++i) d->mocap_pos[i] = env->data()->mocap_pos[i];
    for (int i = 0; i < env->model()->nmocap * 4; ++i)
      d->mocap_quat[i] = env->data()->mocap_quat[i];
    mj_kinematics(env->model(), d);
    const int pinch = mj_name2id(env->model(), mjOBJ_SITE, kPinchSite);
    for (int k = 0; k < 3; ++k) {
      EXPECT_DOUBLE_EQ(env->info().pinch_pos[k], d->site_xpos[3 * pinch + k]) << env->spec().name;
    }
  }
}

TEST(SceneEnvTest, ResetAndStepAllocateNothing) {
  auto env = Scene(2);
  std::vector<float> obs(40);
  const float a[5] = {0.3f, -0.2f, 0.1f, 0.5f, 1.0f};
  env->Reset(1, obs.data());  // warm up
  env->Step(a, obs.data());
  dfc::testing::ScopedAllocCounter counter;
  env->Reset(2, obs.data());
  for (int k = 0; k < 5; ++k) env->Step(a, obs.data());
  env->ResetForCollection(3, obs.data());
  env->SetNewTarget(0.5);
  env->Step(a, obs.data());
  EXPECT_EQ(counter.count(), 0);
}

TEST(SceneEnvTest, TheRegistryMakesSceneAndPuzzleEnvs) {
  for (const auto& [scene, dim] : std::vector<std::pair<std::string, int>>{
           {"scene", 40}, {"puzzle-3x3", 55}, {"puzzle-4x4", 83}}) {
    auto env = MakeManipEnvFor(scene + "-play-singletask-task3-v0", Layout(scene), 3);
    ASSERT_TRUE(env.ok()) << env.status().message();
    EXPECT_EQ((*env)->spec().obs_dim, dim);
    std::vector<float> obs(dim);
    (*env)->Reset(1, obs.data());
    for (float v : obs) EXPECT_TRUE(std::isfinite(v));
  }
}

// --- puzzle ---

TEST(PuzzleEnvTest, DimsAndEveryTasksResetState) {
  for (const char* scene : {"puzzle-3x3", "puzzle-4x4"}) {
    for (int t = 1; t <= 5; ++t) {
      auto env = Puzzle(scene, t);
      const int n = env->layout().buttons;
      EXPECT_EQ(env->spec().obs_dim, n == 9 ? 55 : 83);
      EXPECT_EQ(env->spec().qpos_dim, n == 9 ? 23 : 30);
      EXPECT_EQ(env->spec().max_episode_steps, 500);
      std::vector<float> obs(env->spec().obs_dim);
      env->Reset(4, obs.data());
      const tasks::ManipTask& task = tasks::ManipTaskOf(env->layout(), t);
      std::vector<std::int64_t> s(n);
      env->GetButtonStates(s.data());
      for (int i = 0; i < n; ++i) {
        EXPECT_EQ(s[i], task.button_init[i]) << scene << " task " << t << " button " << i;
        EXPECT_EQ(obs[19 + 4 * i + 1], task.button_init[i] == 0 ? 0.0f : 1.0f);
        EXPECT_GT(env->data()->qpos[14 + i], -0.02);  // every button up
      }
    }
  }
}

// The arm solves puzzle-3x3 task 1 by the GF(2) solution, pressed in order; every press toggles
// the button and its neighbours, the reward counts the matching buttons of the state before
// each step, and the episode terminates in the step after the one that reached the goal (that
// step's reward, judged before its action, is 0; the reaching step's is not).
TEST(PuzzleEnvTest, TheArmSolvesTask1ByTheLightsOutSolution) {
  auto env = Puzzle("puzzle-3x3", 1);
  std::vector<float> obs(55);
  env->Reset(9, obs.data());
  const tasks::ManipTask& task = tasks::ManipTaskOf(env->layout(), 1);
  const std::vector<std::int64_t> init(task.button_init.begin(), task.button_init.end());
  const std::vector<std::int64_t> goal(task.button_goal.begin(), task.button_goal.end());
  const auto presses = tasks::SolveLightsOut(3, 3, init, goal);
  ASSERT_TRUE(presses.has_value());
  std::vector<std::int64_t> expect = init;
  std::vector<StepResult> log;
  auto done = [&] { return !log.empty() && (log.back().terminated || log.back().truncated); };
  auto drive = [&](const Vec3& target, int steps) {
    if (!done()) Drive(env.get(), target, 1, steps, &obs, &log);
  };
  for (std::size_t k = 0; k < presses->size(); ++k) {
    const int b = (*presses)[k];
    const Vec3 top = env->info().button_top[b];
    if (k == 0) PlaceArm(env.get(), {top[0], top[1], top[2] + 0.08});
    drive({top[0], top[1], top[2] + 0.06}, 12);
    drive({top[0], top[1], top[2] - 0.025}, 10);
    drive({top[0], top[1], top[2] + 0.06}, 10);
    tasks::ToggleLightsOut(3, 3, b, expect.data());
    std::vector<std::int64_t> s(9);
    env->GetButtonStates(s.data());
    EXPECT_EQ(s, expect) << "after pressing " << b;
  }
  drive(env->info().pinch_pos, 3);
  ASSERT_GE(log.size(), 2u);
  EXPECT_TRUE(log.back().terminated);
  EXPECT_TRUE(log.back().success);
  EXPECT_FLOAT_EQ(log.back().reward, 0);
  for (const StepResult& r : log) {
    EXPECT_LE(r.reward, 0);
    EXPECT_GE(r.reward, -9);
  }
  EXPECT_LT(log[log.size() - 2].reward, 0);  // the step whose press reached the goal
  EXPECT_FALSE(log[log.size() - 2].terminated);
}

TEST(PuzzleEnvTest, CollectionTargetsAButtonsNextState) {
  auto env = Puzzle("puzzle-4x4", 1);
  std::vector<float> obs(83);
  env->ResetForCollection(21, obs.data());
  std::vector<std::int64_t> s(16);
  env->GetButtonStates(s.data());
  int ones = 0;
  for (auto v : s) ones += static_cast<int>(v);
  EXPECT_GT(ones, 0);
  EXPECT_LT(ones, 16);
  std::array<int, 16> hits{};
  for (int k = 0; k < 1600; ++k) {
    env->SetNewTarget(0.5);
    const ManipInfo& info = env->info();
    EXPECT_EQ(info.target, ManipTarget::kButton);
    EXPECT_EQ(info.target_button_state, 1 - s[info.target_button]);
    ++hits[info.target_button];
  }
  for (int h : hits) EXPECT_GT(h, 50);  // uniform over 16: ~100 each
}

TEST(PuzzleEnvTest, ResetAndStepAllocateNothing) {
  auto env = Puzzle("puzzle-4x4", 4);
  std::vector<float> obs(83);
  const float a[5] = {0.3f, -0.2f, -0.5f, 0.5f, 1.0f};
  env->Reset(1, obs.data());
  env->Step(a, obs.data());
  dfc::testing::ScopedAllocCounter counter;
  env->Reset(2, obs.data());
  for (int k = 0; k < 5; ++k) env->Step(a, obs.data());
  env->ResetForCollection(3, obs.data());
  env->SetNewTarget(0.5);
  env->Step(a, obs.data());
  EXPECT_EQ(counter.count(), 0);
}

}  // namespace
}  // namespace dfc::actor
