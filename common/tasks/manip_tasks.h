// OGBench's manipulation tasks as data: the state layout of each scene (cube-single .. quadruple,
// scene, puzzle-3x3 / 4x4), its five singletask evaluation tasks (init and goal of every cube,
// button, drawer and window) and the singletask success rule: reward = satisfied subtasks -
// subtasks, mask = 1 - all satisfied, judged on the state before the action (docs/tasks.md,
// "The manipulation tasks"). Pure data and pure functions, shared by the environments
// (actor/envs/manip_*), the data generators (actor/experts/manip_*) and the dataset relabel
// (replay/datasets), so that the env's reward and the loader's relabel are one rule.
//
// Thread-safety: immutable data (function-local statics); pure functions.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace dfc::tasks {

enum class ManipFamily { kCube, kScene, kPuzzle };

// A cube / button / drawer / window subtask is satisfied within these (OGBench: 3-D distance of a
// cube's centre to its goal; |q - goal| of the drawer and the window).
constexpr double kCubeSuccessThreshold = 0.04;
constexpr double kSlideSuccessThreshold = 0.04;

// What one scene holds and where its state lives in MuJoCo's qpos / qvel (the order our MJCF
// builds and OGBench's files store: arm 0..5, gripper 6..13, then the objects).
struct ManipLayout {
  std::string scene;  // "cube-single", "cube-double", ..., "scene", "puzzle-3x3", "puzzle-4x4"
  ManipFamily family = ManipFamily::kCube;
  int cubes = 0;        // cube i's free joint: qpos[14 + 7 i .. +7) = xyz, quat wxyz
  int buttons = 0;      // scene 2, puzzle rows * cols
  int puzzle_rows = 0;  // puzzle only: button (r, c) has index r * cols + c, x grows with r
  int puzzle_cols = 0;
  bool drawer_and_window = false;  // scene only
  int obs_dim = 0;
  int qpos_dim = 0;
  int qvel_dim = 0;
  int max_episode_steps = 0;
  int default_task = 1;  // the task of a name without a task number (cube 2, scene 2, puzzle 4)

  int CubeQpos(int i) const { return 14 + 7 * i; }
  int CubeQvel(int i) const { return 14 + 6 * i; }
  // The button's slide joint (scene: after the cube, 21 + i; puzzle: 14 + i).
  int ButtonQpos(int i) const { return 14 + 7 * cubes + i; }
  int ButtonQvel(int i) const { return 14 + 6 * cubes + i; }
  int DrawerQpos() const { return ButtonQpos(buttons); }      // scene only
  int WindowQpos() const { return ButtonQpos(buttons) + 1; }  // scene only
  int DrawerQvel() const { return ButtonQvel(buttons); }
  int WindowQvel() const { return ButtonQvel(buttons) + 1; }
  // The subtasks the singletask reward counts: every cube, every button, the drawer, the window.
  int subtasks() const { return cubes + buttons + (drawer_and_window ? 2 : 0); }
};

// One singletask evaluation task: where it starts and what it asks for.
struct ManipTask {
  std::string name;                                         // OGBench's, e.g. "task1_horizontal"
  std::vector<std::array<double, 3>> cube_init, cube_goal;  // xyz per cube
  std::vector<int> button_init, button_goal;                // 0 / 1 per button
  double drawer_init = 0, drawer_goal = 0;                  // scene: slide q (-0.16 = open)
  double window_init = 0, window_goal = 0;                  // scene: slide q (0.2 = open)
};

// Every scene, in the order docs/tasks.md lists them.
const std::vector<ManipLayout>& ManipLayouts();
// The scene called `scene` ("cube-double", "puzzle-4x4", ...), or nullptr.
const ManipLayout* FindManipLayout(const std::string& scene);
// Task 1..5 of `layout` (checked).
const ManipTask& ManipTaskOf(const ManipLayout& layout, int task);

// The singletask rule of one task. Satisfied counts the subtasks the state meets; the reward of a
// step is Satisfied(state before the action) - subtasks(), its mask 1 - (Satisfied == subtasks).
// `button_states` holds layout.buttons values (may be null when there are none).
struct ManipSuccessRule {
  const ManipLayout* layout = nullptr;
  const ManipTask* task = nullptr;

  int subtasks() const { return layout->subtasks(); }
  int Satisfied(const float* qpos, const std::int64_t* button_states) const;
  int Satisfied(const double* qpos, const std::int64_t* button_states) const;
};

}  // namespace dfc::tasks
