// The lights-out rule and its GF(2) solver (common/tasks/lights_out.h): which buttons one press
// toggles on 3 x 3 and 4 x 4, and that the solver's presses, applied by the rule, take every
// puzzle task's init to its goal (docs/tasks.md, "The puzzle rule").
#include "common/tasks/lights_out.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

#include "common/tasks/manip_tasks.h"

namespace dfc::tasks {
namespace {

using States = std::vector<std::int64_t>;

States Press(int rows, int cols, States s, const std::vector<int>& presses) {
  for (int p : presses) ToggleLightsOut(rows, cols, p, s.data());
  return s;
}

TEST(LightsOutTest, APressTogglesItselfAndItsGridNeighbours) {
  // 3 x 3, index r * 3 + c: a corner has 2 neighbours, an edge 3, the centre 4.
  EXPECT_EQ(Press(3, 3, States(9, 0), {0}), (States{1, 1, 0, 1, 0, 0, 0, 0, 0}));
  EXPECT_EQ(Press(3, 3, States(9, 0), {1}), (States{1, 1, 1, 0, 1, 0, 0, 0, 0}));
  EXPECT_EQ(Press(3, 3, States(9, 0), {4}), (States{0, 1, 0, 1, 1, 1, 0, 1, 0}));
  EXPECT_EQ(Press(3, 3, States(9, 0), {8}), (States{0, 0, 0, 0, 0, 1, 0, 1, 1}));
  // 4 x 4: button (1, 2) = 6 toggles 2, 5, 6, 7, 10; a row's end does not wrap to the next row.
  EXPECT_EQ(Press(4, 4, States(16, 0), {6}),
            (States{0, 0, 1, 0, 0, 1, 1, 1, 0, 0, 1, 0, 0, 0, 0, 0}));
  EXPECT_EQ(Press(4, 4, States(16, 0), {3}),
            (States{0, 0, 1, 1, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0}));
  // Toggling, not setting: a second press undoes the first.
  EXPECT_EQ(Press(3, 3, States(9, 1), {4, 4}), States(9, 1));
}

TEST(LightsOutTest, SolvesEveryPuzzleTaskByTheRule) {
  for (const char* scene : {"puzzle-3x3", "puzzle-4x4"}) {
    const ManipLayout* layout = FindManipLayout(scene);
    ASSERT_NE(layout, nullptr) << scene;
    const int rows = layout->puzzle_rows, cols = layout->puzzle_cols;
    for (int t = 1; t <= 5; ++t) {
      const ManipTask& task = ManipTaskOf(*layout, t);
      const States init(task.button_init.begin(), task.button_init.end());
      const States goal(task.button_goal.begin(), task.button_goal.end());
      ASSERT_EQ(static_cast<int>(init.size()), rows * cols);
      const auto presses = SolveLightsOut(rows, cols, init, goal);
      ASSERT_TRUE(presses.has_value()) << scene << " task " << t;
      EXPECT_EQ(Press(rows, cols, init, *presses), goal) << scene << " task " << t;
      EXPECT_FALSE(presses->empty()) << scene << " task " << t << ": init already is the goal";
    }
  }
}

TEST(LightsOutTest, RandomReachableStatesAreSolvedWithTheFewestPresses) {
  std::mt19937 gen(7);  // fixed seed
  for (int trial = 0; trial < 200; ++trial) {
    const int rows = trial % 2 == 0 ? 3 : 4, cols = rows, n = rows * cols;
    States init(n);
    for (auto& s : init) s = static_cast<std::int64_t>(gen() & 1);
    std::vector<int> hidden;
    for (int j = 0; j < n; ++j) {
      if (gen() & 1) hidden.push_back(j);
    }
    const States goal = Press(rows, cols, init, hidden);
    const auto presses = SolveLightsOut(rows, cols, init, goal);
    ASSERT_TRUE(presses.has_value());
    EXPECT_EQ(Press(rows, cols, init, *presses), goal);
    EXPECT_LE(presses->size(), hidden.size());
  }
  // 3 x 3's rule is invertible: the only solution to "no change" is no press.
  EXPECT_TRUE(SolveLightsOut(3, 3, States(9, 0), States(9, 0))->empty());
  // 4 x 4: the rule's null space is 4-dimensional (16 press sets per reachable goal); the
  // fewest-press answer to a goal one press away is that one press.
  const States one = Press(4, 4, States(16, 0), {5});
  EXPECT_EQ(*SolveLightsOut(4, 4, States(16, 0), one), (std::vector<int>{5}));
}

TEST(LightsOutTest, UnreachableGoalsAreReported) {
  // On 4 x 4 the rule has rank 12: a single lit corner cannot be reached from all-off (it is
  // not orthogonal to the null space), so the solver says so instead of returning presses.
  States goal(16, 0);
  goal[0] = 1;
  EXPECT_FALSE(SolveLightsOut(4, 4, States(16, 0), goal).has_value());
}

}  // namespace
}  // namespace dfc::tasks
