// The manipulation scenes' layouts and task tables, and the singletask success rule: a state at a
// task's goal satisfies every subtask, one moved off by 0.05 (beyond the 0.04 thresholds) does
// not, and the count is per subtask.
#include "common/tasks/manip_tasks.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

namespace dfc::tasks {
namespace {

// A qpos (as stored in a file: float32) and button states that put every object of `task` at
// its goal (or, with `init`, where the task starts); the robot's entries are arbitrary.
struct State {
  std::vector<float> qpos;
  std::vector<std::int64_t> buttons;
};

State AtGoal(const ManipLayout& l, const ManipTask& t, bool init = false) {
  State s;
  s.qpos.assign(l.qpos_dim, 0.3f);
  for (int i = 0; i < l.cubes; ++i) {
    const std::array<double, 3>& xyz = init ? t.cube_init[i] : t.cube_goal[i];
    for (int k = 0; k < 3; ++k) s.qpos[l.CubeQpos(i) + k] = float(xyz[k]);
    s.qpos[l.CubeQpos(i) + 3] = 1;  // quat w: the rule ignores the orientation
  }
  for (int i = 0; i < l.buttons; ++i)
    s.buttons.push_back(init ? t.button_init[i] : t.button_goal[i]);
  if (l.drawer_and_window) {
    s.qpos[l.DrawerQpos()] = float(init ? t.drawer_init : t.drawer_goal);
    s.qpos[l.WindowQpos()] = float(init ? t.window_init : t.window_goal);
  }
  return s;
}

int Satisfied(const ManipLayout& l, const ManipTask& t, const State& s) {
  const ManipSuccessRule rule{&l, &t};
  return rule.Satisfied(s.qpos.data(), s.buttons.empty() ? nullptr : s.buttons.data());
}

TEST(ManipTasksTest, LayoutsHaveOgbenchDimsAndEpisodeLengths) {
  struct Want {
    const char* scene;
    int cubes, buttons, obs, nq, nv, steps, default_task, subtasks;
  };
  const Want want[] = {
      {"cube-single", 1, 0, 28, 21, 20, 200, 2, 1},
      {"cube-double", 2, 0, 37, 28, 26, 500, 2, 2},
      {"cube-triple", 3, 0, 46, 35, 32, 1000, 2, 3},
      {"cube-quadruple", 4, 0, 55, 42, 38, 1000, 2, 4},
      {"scene", 1, 2, 40, 25, 24, 750, 2, 5},
      {"puzzle-3x3", 0, 9, 55, 23, 23, 500, 4, 9},
      {"puzzle-4x4", 0, 16, 83, 30, 30, 500, 4, 16},
  };
  ASSERT_EQ(ManipLayouts().size(), std::size(want));
  for (std::size_t i = 0; i < std::size(want); ++i) {
    const ManipLayout& l = ManipLayouts()[i];
    const Want& w = want[i];
    EXPECT_EQ(l.scene, w.scene);
    EXPECT_EQ(FindManipLayout(w.scene), &l);
    EXPECT_EQ(l.cubes, w.cubes) << w.scene;
    EXPECT_EQ(l.buttons, w.buttons) << w.scene;
    EXPECT_EQ(l.obs_dim, w.obs) << w.scene;
    // 19 proprio + 9 per cube + 4 per button (+ 4 for the drawer and window).
    EXPECT_EQ(l.obs_dim, 19 + 9 * l.cubes + 4 * l.buttons + (l.drawer_and_window ? 4 : 0));
    EXPECT_EQ(l.qpos_dim, w.nq) << w.scene;
    EXPECT_EQ(l.qvel_dim, w.nv) << w.scene;
    EXPECT_EQ(l.max_episode_steps, w.steps) << w.scene;
    EXPECT_EQ(l.default_task, w.default_task) << w.scene;
    EXPECT_EQ(l.subtasks(), w.subtasks) << w.scene;
  }
  EXPECT_EQ(FindManipLayout("puzzle-4x5"), nullptr);
  EXPECT_EQ(FindManipLayout("cube"), nullptr);
}

TEST(ManipTasksTest, QposOffsetsFollowTheModelsJointOrder) {
  const ManipLayout& quad = *FindManipLayout("cube-quadruple");
  EXPECT_EQ(quad.CubeQpos(0), 14);
  EXPECT_EQ(quad.CubeQpos(3), 35);
  EXPECT_EQ(quad.CubeQvel(3), 32);
  EXPECT_EQ(quad.CubeQpos(3) + 7, quad.qpos_dim);
  EXPECT_EQ(quad.CubeQvel(3) + 6, quad.qvel_dim);
  // scene: cube 14..20, button0 21, button1 22, drawer 23, window 24.
  const ManipLayout& scene = *FindManipLayout("scene");
  EXPECT_EQ(scene.ButtonQpos(0), 21);
  EXPECT_EQ(scene.ButtonQpos(1), 22);
  EXPECT_EQ(scene.DrawerQpos(), 23);
  EXPECT_EQ(scene.WindowQpos(), 24);
  EXPECT_EQ(scene.ButtonQvel(0), 20);
  EXPECT_EQ(scene.DrawerQvel(), 22);
  EXPECT_EQ(scene.WindowQvel(), 23);
  const ManipLayout& p44 = *FindManipLayout("puzzle-4x4");
  EXPECT_EQ(p44.ButtonQpos(0), 14);
  EXPECT_EQ(p44.ButtonQpos(15), 29);
  EXPECT_EQ(p44.ButtonQvel(15), 29);
  EXPECT_EQ(p44.puzzle_rows, 4);
  EXPECT_EQ(p44.puzzle_cols, 4);
}

TEST(ManipTasksTest, EveryTaskHasAnEntryPerObject) {
  for (const ManipLayout& l : ManipLayouts()) {
    for (int task = 1; task <= 5; ++task) {
      const ManipTask& t = ManipTaskOf(l, task);
      EXPECT_EQ(t.cube_init.size(), std::size_t(l.cubes)) << l.scene << " task" << task;
      EXPECT_EQ(t.cube_goal.size(), std::size_t(l.cubes)) << l.scene << " task" << task;
      EXPECT_EQ(t.button_init.size(), std::size_t(l.buttons)) << l.scene << " task" << task;
      EXPECT_EQ(t.button_goal.size(), std::size_t(l.buttons)) << l.scene << " task" << task;
      EXPECT_EQ(t.name.rfind("task" + std::to_string(task), 0), 0u) << t.name;
    }
  }
}

TEST(ManipTasksTest, TablesHoldOgbenchsNumbers) {
  const ManipTask& single2 = ManipTaskOf(*FindManipLayout("cube-single"), 2);
  EXPECT_EQ(single2.name, "task2_vertical1");
  EXPECT_EQ(single2.cube_init[0], (std::array<double, 3>{.35, 0, .02}));
  EXPECT_EQ(single2.cube_goal[0], (std::array<double, 3>{.5, 0, .02}));
  const ManipTask& double5 = ManipTaskOf(*FindManipLayout("cube-double"), 5);
  EXPECT_EQ(double5.cube_goal[1], (std::array<double, 3>{.425, 0, .06}));  // the stack
  const ManipTask& quad3 = ManipTaskOf(*FindManipLayout("cube-quadruple"), 3);
  EXPECT_EQ(quad3.cube_init[3], (std::array<double, 3>{.425, .02, .06}));
  EXPECT_EQ(quad3.cube_goal[0], (std::array<double, 3>{.525, -.2, .02}));
  const ManipTask& scene4 = ManipTaskOf(*FindManipLayout("scene"), 4);
  EXPECT_EQ(scene4.name, "task4_put_in_drawer");
  EXPECT_EQ(scene4.cube_goal[0], (std::array<double, 3>{.33, -.356, .065986}));
  EXPECT_EQ(scene4.button_goal, (std::vector<int>{1, 0}));
  const ManipTask& scene2 = ManipTaskOf(*FindManipLayout("scene"), 2);
  EXPECT_EQ(scene2.drawer_init, -.16);
  EXPECT_EQ(scene2.window_init, .2);
  EXPECT_EQ(scene2.drawer_goal, 0);
  EXPECT_EQ(scene2.window_goal, 0);
  // Puzzle rows are the x index, row-major: 3x3 task1's goal 110/101/011.
  const ManipTask& p1 = ManipTaskOf(*FindManipLayout("puzzle-3x3"), 1);
  EXPECT_EQ(p1.button_init, std::vector<int>(9, 0));
  EXPECT_EQ(p1.button_goal, (std::vector<int>{1, 1, 0, 1, 0, 1, 0, 1, 1}));
  const ManipTask& p5 = ManipTaskOf(*FindManipLayout("puzzle-4x4"), 5);
  EXPECT_EQ(p5.button_init, (std::vector<int>{0, 1, 0, 1, 0, 0, 1, 0, 0, 0, 0, 1, 1, 0, 0, 0}));
  EXPECT_EQ(p5.button_goal, std::vector<int>(16, 0));
}

TEST(ManipTasksTest, StateAtTheGoalSatisfiesEverySubtaskAndItsInitDoesNot) {
  for (const ManipLayout& l : ManipLayouts()) {
    for (int task = 1; task <= 5; ++task) {
      const ManipTask& t = ManipTaskOf(l, task);
      const State s = AtGoal(l, t);
      EXPECT_EQ(Satisfied(l, t, s), l.subtasks()) << l.scene << " task" << task;
      // The double overload (the env's state) agrees.
      const std::vector<double> q(s.qpos.begin(), s.qpos.end());
      const ManipSuccessRule rule{&l, &t};
      EXPECT_EQ(rule.Satisfied(q.data(), s.buttons.empty() ? nullptr : s.buttons.data()),
                l.subtasks());
      EXPECT_EQ(rule.subtasks(), l.subtasks());
      // Every task asks for something: where it starts is not its goal.
      EXPECT_LT(Satisfied(l, t, AtGoal(l, t, /*init=*/true)), l.subtasks())
          << l.scene << " task" << task;
    }
  }
}

TEST(ManipTasksTest, EachSubtaskOffByMoreThanItsThresholdCountsOnceLess) {
  for (const ManipLayout& l : ManipLayouts()) {
    const ManipTask& t = ManipTaskOf(l, l.default_task);
    const State goal = AtGoal(l, t);
    for (int i = 0; i < l.cubes; ++i) {
      for (int axis = 0; axis < 3; ++axis) {  // the distance is 3-D: z counts too
        State off = goal, near = goal;
        off.qpos[l.CubeQpos(i) + axis] += 0.05f;
        near.qpos[l.CubeQpos(i) + axis] += 0.035f;
        EXPECT_EQ(Satisfied(l, t, off), l.subtasks() - 1) << l.scene << " cube " << i;
        EXPECT_EQ(Satisfied(l, t, near), l.subtasks()) << l.scene << " cube " << i;
      }
      // 0.03 on two axes is 0.042 in 3-D: not satisfied, though each axis is within 0.04.
      State diag = goal;
      diag.qpos[l.CubeQpos(i)] += 0.03f;
      diag.qpos[l.CubeQpos(i) + 2] += 0.03f;
      EXPECT_EQ(Satisfied(l, t, diag), l.subtasks() - 1) << l.scene << " cube " << i;
    }
    for (int i = 0; i < l.buttons; ++i) {
      State off = goal;
      off.buttons[i] = 1 - off.buttons[i];
      EXPECT_EQ(Satisfied(l, t, off), l.subtasks() - 1) << l.scene << " button " << i;
    }
    if (l.drawer_and_window) {
      for (int slide : {l.DrawerQpos(), l.WindowQpos()}) {
        for (float d : {0.05f, -0.05f}) {
          State off = goal;
          off.qpos[slide] += d;
          EXPECT_EQ(Satisfied(l, t, off), l.subtasks() - 1) << l.scene << " slide " << slide;
        }
        State near = goal;
        near.qpos[slide] -= 0.035f;
        EXPECT_EQ(Satisfied(l, t, near), l.subtasks()) << l.scene << " slide " << slide;
      }
    }
  }
}

TEST(ManipTasksTest, SatisfiedCountsEveryMissedSubtask) {
  const ManipLayout& scene = *FindManipLayout("scene");
  const ManipTask& t = ManipTaskOf(scene, 3);
  State s = AtGoal(scene, t);
  s.qpos[scene.CubeQpos(0) + 1] -= 0.2f;
  s.buttons[1] = 0;                      // goal 1
  s.qpos[scene.DrawerQpos()] = 0;        // goal -0.16
  EXPECT_EQ(Satisfied(scene, t, s), 2);  // button 0 and the window
  s.qpos[scene.WindowQpos()] = 0.2f;     // goal 0
  EXPECT_EQ(Satisfied(scene, t, s), 1);
  const ManipLayout& p33 = *FindManipLayout("puzzle-3x3");
  const ManipTask& p4 = ManipTaskOf(p33, 4);
  State init;
  init.qpos.assign(p33.qpos_dim, 0);
  init.buttons.assign(p4.button_init.begin(), p4.button_init.end());  // 010/101/010 vs all 1
  EXPECT_EQ(Satisfied(p33, p4, init), 4);
}

}  // namespace
}  // namespace dfc::tasks
