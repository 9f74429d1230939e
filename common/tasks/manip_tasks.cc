#include "common/tasks/manip_tasks.h"

#include <cmath>

#include "common/check.h"

namespace dfc::tasks {
namespace {

using Xyz = std::array<double, 3>;

// The 19-D proprio prefix every scene's observation starts with, and the size of each object's
// block (docs/tasks.md, "The manipulation tasks").
constexpr int kProprioDims = 19, kCubeObs = 9, kButtonObs = 4, kSlidesObs = 4;
// Arm 6 + gripper 8 joints before the objects; a cube's free joint: qpos 7, qvel 6.
constexpr int kRobotQ = 14;

ManipLayout Cubes(const std::string& scene, int cubes, int max_episode_steps) {
  ManipLayout l;
  l.scene = scene;
  l.family = ManipFamily::kCube;
  l.cubes = cubes;
  l.obs_dim = kProprioDims + kCubeObs * cubes;
  l.qpos_dim = kRobotQ + 7 * cubes;
  l.qvel_dim = kRobotQ + 6 * cubes;
  l.max_episode_steps = max_episode_steps;
  l.default_task = 2;  // OGBench's cube_env default
  return l;
}

ManipLayout Scene() {
  ManipLayout l;
  l.scene = "scene";
  l.family = ManipFamily::kScene;
  l.cubes = 1;
  l.buttons = 2;
  l.drawer_and_window = true;
  l.obs_dim = kProprioDims + kCubeObs + kButtonObs * 2 + kSlidesObs;  // 40
  l.qpos_dim = kRobotQ + 7 + 2 + 2;                                   // 25
  l.qvel_dim = kRobotQ + 6 + 2 + 2;                                   // 24
  l.max_episode_steps = 750;
  l.default_task = 2;
  return l;
}

ManipLayout Puzzle(int rows, int cols) {
  ManipLayout l;
  l.scene = "puzzle-" + std::to_string(rows) + "x" + std::to_string(cols);
  l.family = ManipFamily::kPuzzle;
  l.buttons = rows * cols;
  l.puzzle_rows = rows;
  l.puzzle_cols = cols;
  l.obs_dim = kProprioDims + kButtonObs * l.buttons;
  l.qpos_dim = l.qvel_dim = kRobotQ + l.buttons;
  l.max_episode_steps = 500;
  l.default_task = 4;
  return l;
}

// A cube on the floor (its centre 0.02 above it).
Xyz F(double x, double y) { return {x, y, 0.02}; }

ManipTask CubeTask(std::string name, std::vector<Xyz> init, std::vector<Xyz> goal) {
  ManipTask t;
  t.name = std::move(name);
  t.cube_init = std::move(init);
  t.cube_goal = std::move(goal);
  return t;
}

// A puzzle grid written row by row ("110/101/011"): row r is the r-th x position, so the button
// index is r * cols + c, as the layout's.
std::vector<int> Grid(const std::string& rows) {
  std::vector<int> states;
  for (char c : rows) {
    if (c == '0' || c == '1') states.push_back(c - '0');
  }
  return states;
}

ManipTask PuzzleTask(int number, const std::string& init, const std::string& goal) {
  ManipTask t;
  t.name = "task" + std::to_string(number);
  t.button_init = Grid(init);
  t.button_goal = Grid(goal);
  return t;
}

ManipTask SceneTask(std::string name, Xyz cube_init, std::vector<int> buttons_init,
                    double drawer_init, double window_init, Xyz cube_goal,
                    std::vector<int> buttons_goal, double drawer_goal, double window_goal) {
  ManipTask t;
  t.name = std::move(name);
  t.cube_init = {cube_init};
  t.cube_goal = {cube_goal};
  t.button_init = std::move(buttons_init);
  t.button_goal = std::move(buttons_goal);
  t.drawer_init = drawer_init;
  t.drawer_goal = drawer_goal;
  t.window_init = window_init;
  t.window_goal = window_goal;
  return t;
}

// OGBench's five tasks of each scene, in ManipLayouts' order.
std::vector<std::vector<ManipTask>> AllTasks() {
  std::vector<std::vector<ManipTask>> all;
  all.push_back({
      CubeTask("task1_horizontal", {F(.425, .1)}, {F(.425, -.1)}),
      CubeTask("task2_vertical1", {F(.35, 0)}, {F(.5, 0)}),
      CubeTask("task3_vertical2", {F(.5, 0)}, {F(.35, 0)}),
      CubeTask("task4_diagonal1", {F(.35, -.2)}, {F(.5, .2)}),
      CubeTask("task5_diagonal2", {F(.35, .2)}, {F(.5, -.2)}),
  });
  all.push_back({
      CubeTask("task1_single_pnp", {F(.425, 0), F(.425, -.1)}, {F(.425, 0), F(.425, .1)}),
      CubeTask("task2_double_pnp1", {F(.35, -.1), F(.5, -.1)}, {F(.35, .1), F(.5, .1)}),
      CubeTask("task3_double_pnp2", {F(.35, 0), F(.5, 0)}, {F(.425, -.2), F(.425, .2)}),
      CubeTask("task4_swap", {F(.425, -.1), F(.425, .1)}, {F(.425, .1), F(.425, -.1)}),
      CubeTask("task5_stack", {F(.425, -.2), F(.425, .2)}, {{.425, 0, .02}, {.425, 0, .06}}),
  });
  all.push_back({
      CubeTask("task1_single_pnp", {F(.35, -.1), F(.35, .1), F(.5, -.1)},
               {F(.35, -.1), F(.35, .1), F(.5, .1)}),
      CubeTask("task2_triple_pnp", {F(.35, -.2), F(.35, 0), F(.35, .2)},
               {F(.5, 0), F(.5, .2), F(.5, -.2)}),
      CubeTask("task3_pnp_from_stack", {{.425, .2, .02}, {.425, .2, .06}, {.425, .2, .10}},
               {F(.35, -.1), F(.5, -.2), F(.5, 0)}),
      CubeTask("task4_cycle", {F(.35, 0), F(.5, -.1), F(.5, .1)},
               {F(.5, -.1), F(.5, .1), F(.35, 0)}),
      CubeTask("task5_stack", {F(.35, -.1), F(.5, -.2), F(.5, 0)},
               {{.425, .2, .02}, {.425, .2, .06}, {.425, .2, .10}}),
  });
  all.push_back({
      CubeTask("task1_double_pnp", {F(.35, -.1), F(.35, .1), F(.5, -.1), F(.5, .1)},
               {F(.35, -.25), F(.35, .1), F(.5, -.1), F(.5, .25)}),
      CubeTask("task2_quadruple_pnp", {F(.325, -.2), F(.325, .2), F(.525, -.2), F(.525, .2)},
               {F(.375, .1), F(.475, .1), F(.375, -.1), F(.475, -.1)}),
      CubeTask("task3_pnp_from_square",
               {{.425, -.02, .02}, {.425, .02, .02}, {.425, -.02, .06}, {.425, .02, .06}},
               {F(.525, -.2), F(.325, .2), F(.325, -.2), F(.525, .2)}),
      CubeTask("task4_cycle", {F(.525, -.1), F(.525, .1), F(.325, .1), F(.325, -.1)},
               {F(.525, .1), F(.325, .1), F(.325, -.1), F(.525, -.1)}),
      CubeTask("task5_stack", {F(.5, -.05), F(.5, -.2), F(.35, -.2), F(.35, -.05)},
               {{.425, .2, .02}, {.425, .2, .06}, {.425, .2, .10}, {.425, .2, .14}}),
  });
  // The drawer's q = -0.16 is open, the window's 0.2 is open. The put-in-drawer goal's y, -0.356,
  // is where the closing drawer leaves a cube against the wall at y = -0.38.
  const Xyz in_drawer = {.33, -.356, .065986};
  all.push_back({
      SceneTask("task1_open", F(.35, .05), {1, 1}, 0, 0, F(.35, .05), {1, 1}, -.16, .2),
      SceneTask("task2_unlock_and_lock", F(.35, -.05), {0, 0}, -.16, .2, F(.35, -.05), {0, 0}, 0,
                0),
      SceneTask("task3_rearrange_medium", F(.4, -.05), {1, 0}, 0, .2, F(.4, .15), {1, 1}, -.16, 0),
      SceneTask("task4_put_in_drawer", F(.35, .05), {0, 0}, 0, 0, in_drawer, {1, 0}, 0, 0),
      SceneTask("task5_rearrange_hard", F(.35, .15), {0, 0}, 0, 0, in_drawer, {0, 0}, 0, .2),
  });
  all.push_back({
      PuzzleTask(1, "000/000/000", "110/101/011"),
      PuzzleTask(2, "111/111/111", "011/111/111"),
      PuzzleTask(3, "010/111/010", "101/010/101"),
      PuzzleTask(4, "010/101/010", "111/111/111"),
      PuzzleTask(5, "111/111/111", "101/101/101"),
  });
  all.push_back({
      PuzzleTask(1, "0000/0000/0000/0000", "1111/1111/1111/1111"),
      PuzzleTask(2, "1111/1111/1111/1111", "1111/1001/1001/1111"),
      PuzzleTask(3, "1000/0000/0000/0001", "0101/1010/0101/1010"),
      PuzzleTask(4, "1001/1001/1001/1001", "0000/0000/0000/0000"),
      PuzzleTask(5, "0101/0010/0001/1000", "0000/0000/0000/0000"),
  });
  return all;
}

const std::vector<std::vector<ManipTask>>& TheTasks() {
  static const std::vector<std::vector<ManipTask>> tasks = AllTasks();
  return tasks;
}

template <typename T>
int CountSatisfied(const ManipLayout& layout, const ManipTask& task, const T* qpos,
                   const std::int64_t* button_states) {
  int satisfied = 0;
  for (int i = 0; i < layout.cubes; ++i) {
    const T* p = qpos + layout.CubeQpos(i);
    const Xyz& g = task.cube_goal[i];
    // In double, as OGBench's relabel (float32 qpos minus float64 goal promotes to float64).
    const double dx = double(p[0]) - g[0], dy = double(p[1]) - g[1], dz = double(p[2]) - g[2];
    if (std::sqrt(dx * dx + dy * dy + dz * dz) <= kCubeSuccessThreshold) ++satisfied;
  }
  if (layout.buttons > 0) {
    DFC_CHECK(button_states != nullptr) << layout.scene << " has buttons: pass their states";
  }
  for (int i = 0; i < layout.buttons; ++i) {
    if (button_states[i] == task.button_goal[i]) ++satisfied;
  }
  if (layout.drawer_and_window) {
    if (std::abs(double(qpos[layout.DrawerQpos()]) - task.drawer_goal) <= kSlideSuccessThreshold)
      ++satisfied;
    if (std::abs(double(qpos[layout.WindowQpos()]) - task.window_goal) <= kSlideSuccessThreshold)
      ++satisfied;
  }
  return satisfied;
}

}  // namespace

const std::vector<ManipLayout>& ManipLayouts() {
  static const std::vector<ManipLayout> layouts = {
      Cubes("cube-single", 1, 200),
      Cubes("cube-double", 2, 500),
      Cubes("cube-triple", 3, 1000),
      Cubes("cube-quadruple", 4, 1000),
      Scene(),
      Puzzle(3, 3),
      Puzzle(4, 4),
  };
  return layouts;
}

const ManipLayout* FindManipLayout(const std::string& scene) {
  for (const ManipLayout& l : ManipLayouts()) {
    if (l.scene == scene) return &l;
  }
  return nullptr;
}

const ManipTask& ManipTaskOf(const ManipLayout& layout, int task) {
  DFC_CHECK(task >= 1 && task <= 5) << layout.scene << " has tasks 1..5, not " << task;
  const std::vector<ManipLayout>& layouts = ManipLayouts();
  for (std::size_t i = 0; i < layouts.size(); ++i) {
    if (layouts[i].scene == layout.scene) return TheTasks()[i][task - 1];
  }
  DFC_CHECK(false) << "not a layout of ManipLayouts(): " << layout.scene;
  return TheTasks()[0][0];
}

int ManipSuccessRule::Satisfied(const float* qpos, const std::int64_t* button_states) const {
  return CountSatisfied(*layout, *task, qpos, button_states);
}

int ManipSuccessRule::Satisfied(const double* qpos, const std::int64_t* button_states) const {
  return CountSatisfied(*layout, *task, qpos, button_states);
}

}  // namespace dfc::tasks
