// Every singletask task1..5 goal is reachable (slow label): a scripted solver built from the play
// oracle's pieces (actor/experts/manip_plan_oracle.h, noise off) in TASK mode, within the
// episode length, in >= 90 % of 10 seeded episodes per task; the rates are printed.
//   cube: pick-and-place each cube to its goal; a cube is picked only when nothing lies on it,
//         and placed only where its goal is free (a swap parks one cube aside first); goals are
//         filled bottom-up so stacks build.
//   puzzle: the lights-out solution over GF(2) (common/tasks/lights_out.h) from the current
//         states, pressed one at a time with the button plan (gripper closed), re-solved after
//         each press (so a missed press is made up).
//   scene: a fixed order: unlock what must move (button 0 the drawer, button 1 the window);
//         the cube to its goal (one bound for the drawer into the opened drawer at (0.33,
//         -0.24, 0.066), OGBench's in-drawer target), then the drawer and the window to their
//         goals, and the buttons to their goal states (lock).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "actor/envs/manip_env.h"
#include "actor/experts/manip_collector.h"
#include "actor/experts/manip_plan_oracle.h"
#include "common/tasks/lights_out.h"
#include "common/tasks/manip_tasks.h"
#include "tests/actor/experts/manip_test_envs.h"

namespace dfc::actor {
namespace {

double DistXy(const Vec3& a, const std::array<double, 3>& b) {
  return std::hypot(a[0] - b[0], a[1] - b[1]);
}

// Runs one plan (the oracle reset on `target`) to its end; false if the episode ended first.
// `solved` turns true when a step reports success (judged before the step, as the env does).
bool RunPlan(ManipEnv& env, ManipPlanOracle& oracle, const ManipInfo& target, Rng& rng,
             bool* solved) {
  oracle.Reset(target, rng);
  float obs[128];
  while (!oracle.done()) {
    double a[5];
    oracle.SelectAction(env.info(), a);
    const float action[5] = {float(a[0]), float(a[1]), float(a[2]), float(a[3]), float(a[4])};
    const StepResult r = env.Step(action, obs);
    if (r.success) *solved = true;
    if (r.terminated || r.truncated) return false;
  }
  return true;
}

// The cube solver: true if the task's success was reported within the episode.
bool SolveCubes(ManipEnv& env, std::uint64_t seed) {
  const tasks::ManipLayout& layout = env.layout();
  const tasks::ManipTask& task = tasks::ManipTaskOf(layout, env.task());
  float obs[128];
  env.Reset(seed, obs);
  ManipPlanOptions po = DefaultPlanOptions(layout.family);
  po.noise = 0;
  ManipPlanOracle oracle(po);
  Rng rng(seed ^ 0x5eed);
  bool solved = false;
  const int n = layout.cubes;
  for (int round = 0; round < 3 * n && !solved; ++round) {
    const ManipInfo& info = env.info();
    auto at_goal = [&](int i) {
      const Vec3& p = info.cube_pos[i];
      const auto& g = task.cube_goal[i];
      return std::sqrt((p[0] - g[0]) * (p[0] - g[0]) + (p[1] - g[1]) * (p[1] - g[1]) +
                       (p[2] - g[2]) * (p[2] - g[2])) <= tasks::kCubeSuccessThreshold;
    };
    auto covered = [&](int i) {  // another cube lies on i
      for (int j = 0; j < n; ++j) {
        if (j != i && info.cube_pos[j][2] > info.cube_pos[i][2] + 0.02 &&
            DistXy(info.cube_pos[j], {info.cube_pos[i][0], info.cube_pos[i][1], 0}) < 0.03) {
          return true;
        }
      }
      return false;
    };
    auto goal_free = [&](int i) {  // no other cube where i goes (a stack's base is wanted there)
      for (int j = 0; j < n; ++j) {
        if (j == i || DistXy(info.cube_pos[j], task.cube_goal[i]) > 0.05) continue;
        const bool base = info.cube_pos[j][2] < task.cube_goal[i][2] - 0.02 && at_goal(j);
        if (!base) return false;
      }
      // A stacked goal needs its base in place first.
      return task.cube_goal[i][2] < 0.04 || [&] {
        for (int j = 0; j < n; ++j) {
          if (j != i && DistXy(info.cube_pos[j], task.cube_goal[i]) < 0.03 && at_goal(j)) {
            return true;
          }
        }
        return false;
      }();
    };
    int pick = -1;
    bool park = false;
    for (int i = 0; i < n && pick < 0; ++i) {
      if (!at_goal(i) && !covered(i) && goal_free(i)) pick = i;
    }
    if (pick < 0) {  // a cycle (a swap): park a movable cube at a free spot
      for (int i = 0; i < n && pick < 0; ++i) {
        if (!at_goal(i) && !covered(i)) pick = i;
      }
      park = true;
    }
    if (pick < 0) break;
    ManipInfo target = info;
    target.target = ManipTarget::kCube;
    target.target_cube = pick;
    target.target_cube_yaw = 0;
    if (park) {
      // The free spot of the cube bounds farthest from every cube and goal.
      double best = -1;
      for (double x = 0.3; x <= 0.55; x += 0.05) {
        for (double y = -0.3; y <= 0.3; y += 0.05) {
          double nearest = 1e9;
          for (int j = 0; j < n; ++j) {
            nearest = std::min(nearest, DistXy(info.cube_pos[j], {x, y, 0}));
            nearest =
                std::min(nearest, std::hypot(task.cube_goal[j][0] - x, task.cube_goal[j][1] - y));
          }
          if (nearest > best) {
            best = nearest;
            target.target_cube_pos = {x, y, 0.02};
          }
        }
      }
    } else {
      target.target_cube_pos = {task.cube_goal[pick][0], task.cube_goal[pick][1],
                                task.cube_goal[pick][2]};
    }
    if (!RunPlan(env, oracle, target, rng, &solved)) break;
  }
  // Hold still until the success flag (judged before each step) is reported.
  for (int t = 0; t < 3 && !solved && env.episode_step() < env.spec().max_episode_steps; ++t) {
    const float still[5] = {0, 0, 0, 0, -1};
    const StepResult r = env.Step(still, obs);
    if (r.success) solved = true;
    if (r.terminated || r.truncated) break;
  }
  return solved;
}

// Steps with a still, open-handed action until the (pre-step) success flag shows; true if it did.
bool HoldForSuccess(ManipEnv& env, bool solved, float grip) {
  float obs[128];
  for (int t = 0; t < 3 && !solved && env.episode_step() < env.spec().max_episode_steps; ++t) {
    const float still[5] = {0, 0, 0, 0, grip};
    const StepResult r = env.Step(still, obs);
    if (r.success) solved = true;
    if (r.terminated || r.truncated) break;
  }
  return solved;
}

// Presses `button` with the button plan; false when the episode ended.
bool Press(ManipEnv& env, ManipPlanOracle& oracle, int button, Rng& rng, bool* solved) {
  ManipInfo target = env.info();
  target.target = ManipTarget::kButton;
  target.target_button = button;
  target.target_button_top = env.info().button_top[button];
  return RunPlan(env, oracle, target, rng, solved);
}

bool SolvePuzzle(ManipEnv& env, std::uint64_t seed) {
  const tasks::ManipLayout& layout = env.layout();
  const tasks::ManipTask& task = tasks::ManipTaskOf(layout, env.task());
  float obs[128];
  env.Reset(seed, obs);
  ManipPlanOptions po = DefaultPlanOptions(layout.family);
  po.noise = 0;
  ManipPlanOracle oracle(po);
  Rng rng(seed ^ 0x9e3779b9);
  bool solved = false;
  const int n = layout.buttons;
  const std::vector<std::int64_t> goal(task.button_goal.begin(), task.button_goal.end());
  while (!solved) {
    const ManipInfo& info = env.info();
    const std::vector<std::int64_t> now(info.button_state.begin(), info.button_state.begin() + n);
    const auto presses = tasks::SolveLightsOut(layout.puzzle_rows, layout.puzzle_cols, now, goal);
    EXPECT_TRUE(presses.has_value()) << layout.scene << " task" << env.task();
    if (!presses || presses->empty()) break;
    if (!Press(env, oracle, presses->front(), rng, &solved)) break;
  }
  return HoldForSuccess(env, solved, 1);
}

TEST(ManipSolver, EveryPuzzleTaskGoalIsReachable) {
  for (const char* scene : {"puzzle-3x3", "puzzle-4x4"}) {
    const tasks::ManipLayout* layout = tasks::FindManipLayout(scene);
    ASSERT_NE(layout, nullptr);
    for (int task = 1; task <= 5; ++task) {
      auto env = testing::MakeTaskEnv(*layout, task);
      ASSERT_TRUE(env.ok()) << env.status().message();
      int solved = 0;
      for (std::uint64_t seed = 0; seed < 10; ++seed) solved += SolvePuzzle(**env, seed);
      std::printf("%s task%d: solved %d / 10 within %d steps\n", scene, task, solved,
                  layout->max_episode_steps);
      EXPECT_GE(solved, 9) << scene << " task" << task;
    }
  }
}

bool SlideOnce(ManipEnv& env, ManipPlanOracle& oracle, bool window, double goal, Rng& rng,
               bool* solved) {
  ManipInfo target = env.info();
  if (window) {
    target.target = ManipTarget::kWindow;
    target.target_window_handle = target.window_handle;
    target.target_window_handle[0] += goal - target.window_q;  // handle x = 0.286 + q
  } else {
    target.target = ManipTarget::kDrawer;
    target.target_drawer_handle = target.drawer_handle;
    target.target_drawer_handle[1] -= goal - target.drawer_q;  // handle y = -0.24 - q
  }
  return RunPlan(env, oracle, target, rng, solved);
}

// Slides the drawer (or window) toward q = goal with the handle plan, aiming 3 cm past it (the
// goals sit at the slides' limits, and the open-loop plan falls short as the grasp slips), and
// tries again up to twice while it is more than 2 cm off; false when the episode ended.
bool Slide(ManipEnv& env, ManipPlanOracle& oracle, bool window, double goal, Rng& rng,
           bool* solved) {
  for (int attempt = 0; attempt < 3; ++attempt) {
    const double q = window ? env.info().window_q : env.info().drawer_q;
    if (std::abs(q - goal) <= 0.02) return true;
    const double aim = goal + (goal > q ? 0.03 : -0.03);
    if (!SlideOnce(env, oracle, window, aim, rng, solved)) return false;
  }
  return true;
}

bool PlaceCube(ManipEnv& env, ManipPlanOracle& oracle, const Vec3& where, Rng& rng, bool* solved) {
  ManipInfo target = env.info();
  target.target = ManipTarget::kCube;
  target.target_cube = 0;
  target.target_cube_pos = where;
  target.target_cube_yaw = 0;
  return RunPlan(env, oracle, target, rng, solved);
}

bool SolveScene(ManipEnv& env, std::uint64_t seed) {
  const tasks::ManipTask& task = tasks::ManipTaskOf(env.layout(), env.task());
  float obs[128];
  env.Reset(seed, obs);
  ManipPlanOptions po = DefaultPlanOptions(tasks::ManipFamily::kScene);
  po.noise = 0;
  ManipPlanOracle oracle(po);
  Rng rng(seed ^ 0x51ce);
  bool solved = false;
  const Vec3 cube_goal = {task.cube_goal[0][0], task.cube_goal[0][1], task.cube_goal[0][2]};
  const bool into_drawer = cube_goal[1] < -0.3;
  auto run = [&]() -> bool {
    const ManipInfo& i = env.info();
    const bool move_drawer = into_drawer || std::abs(i.drawer_q - task.drawer_goal) > 0.02;
    const bool move_window = std::abs(i.window_q - task.window_goal) > 0.02;
    if (move_drawer && i.button_state[0] == 0 && !Press(env, oracle, 0, rng, &solved)) {
      return false;
    }
    if (move_window && env.info().button_state[1] == 0 && !Press(env, oracle, 1, rng, &solved)) {
      return false;
    }
    // The cube first: an open drawer reaches into the cube's space, and the arm would bump it.
    if (into_drawer) {
      if (!Slide(env, oracle, false, -0.16, rng, &solved)) return false;
      if (!PlaceCube(env, oracle, {0.33, -0.24, 0.066}, rng, &solved)) return false;
    } else {
      const Vec3& cube = env.info().cube_pos[0];
      const double off = std::sqrt((cube[0] - cube_goal[0]) * (cube[0] - cube_goal[0]) +
                                   (cube[1] - cube_goal[1]) * (cube[1] - cube_goal[1]) +
                                   (cube[2] - cube_goal[2]) * (cube[2] - cube_goal[2]));
      if (off > 0.02 && !PlaceCube(env, oracle, cube_goal, rng, &solved)) return false;
    }
    if (!Slide(env, oracle, false, task.drawer_goal, rng, &solved)) return false;
    if (!Slide(env, oracle, true, task.window_goal, rng, &solved)) return false;
    for (int b = 0; b < 2; ++b) {
      if (env.info().button_state[b] != task.button_goal[b] &&
          !Press(env, oracle, b, rng, &solved)) {
        return false;
      }
    }
    return true;
  };
  if (run()) solved = HoldForSuccess(env, solved, -1);
  return solved;
}

TEST(ManipSolver, EverySceneTaskGoalIsReachable) {
  const tasks::ManipLayout* layout = tasks::FindManipLayout("scene");
  ASSERT_NE(layout, nullptr);
  for (int task = 1; task <= 5; ++task) {
    auto env = testing::MakeTaskEnv(*layout, task);
    ASSERT_TRUE(env.ok()) << env.status().message();
    int solved = 0;
    for (std::uint64_t seed = 0; seed < 10; ++seed) solved += SolveScene(**env, seed);
    std::printf("scene task%d: solved %d / 10 within %d steps\n", task, solved,
                layout->max_episode_steps);
    EXPECT_GE(solved, 9) << "scene task" << task;
  }
}

TEST(ManipSolver, EveryCubeTaskGoalIsReachable) {
  for (const char* scene : {"cube-single", "cube-double", "cube-triple", "cube-quadruple"}) {
    const tasks::ManipLayout* layout = tasks::FindManipLayout(scene);
    ASSERT_NE(layout, nullptr);
    for (int task = 1; task <= 5; ++task) {
      auto env = testing::MakeTaskEnv(*layout, task);
      ASSERT_TRUE(env.ok()) << env.status().message();
      int solved = 0;
      for (std::uint64_t seed = 0; seed < 10; ++seed) solved += SolveCubes(**env, seed);
      std::printf("%s task%d: solved %d / 10 within %d steps\n", scene, task, solved,
                  layout->max_episode_steps);
      EXPECT_GE(solved, 9) << scene << " task" << task;
    }
  }
}

}  // namespace
}  // namespace dfc::actor
