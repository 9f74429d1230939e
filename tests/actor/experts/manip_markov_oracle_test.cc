// The noisy datasets' Markov oracle (actor/experts/manip_markov_oracle.h) on synthetic privileged
// states: each phase of the cube, button, drawer and window oracles is entered where OGBench's
// thresholds say, shape_diff makes small moves full-scale, and the step limits end a subtask.
#include "actor/experts/manip_markov_oracle.h"

#include <gtest/gtest.h>

#include <cmath>

namespace dfc::actor {
namespace {

ManipInfo CubeInfo() {
  ManipInfo info;
  info.pinch_pos = {0.4, 0.1, 0.3};
  info.cubes = 1;
  info.cube_pos[0] = {0.45, -0.1, 0.02};
  info.target = ManipTarget::kCube;
  info.target_cube_pos = {0.35, 0.2, 0.02};
  return info;
}

TEST(ManipMarkovOracle, CubePhases) {
  ManipMarkovOracle oracle(DefaultMarkovOptions(tasks::ManipFamily::kCube));
  ManipInfo info = CubeInfo();
  Rng rng(1);
  oracle.Reset(info, rng);
  EXPECT_EQ(oracle.max_steps(), 200);
  double a[5];
  oracle.SelectAction(info, a);
  EXPECT_EQ(oracle.phase(), 1);  // above the cube: toward (0.45, -0.1, 0.2), gripper open
  EXPECT_EQ(a[4], -1);
  // diff (0.05, -0.2, -0.1) is 0.229 m long: stretched to 0.4, times 5, then clipped.
  const double norm = std::sqrt(0.05 * 0.05 + 0.2 * 0.2 + 0.1 * 0.1);
  EXPECT_NEAR(a[0], 0.05 / (norm + 1e-6) * 0.4 * 5, 1e-12);
  EXPECT_EQ(a[1], -1);
  EXPECT_NEAR(a[2], -0.1 / (norm + 1e-6) * 0.4 * 5, 1e-12);
  info.pinch_pos = {0.46, -0.09, 0.2};  // xy within 0.04
  oracle.SelectAction(info, a);
  EXPECT_EQ(oracle.phase(), 2);
  EXPECT_EQ(a[2], -1);                  // down, full scale (shape_diff stretched the 0.18 m to 0.4)
  info.pinch_pos = {0.45, -0.1, 0.03};  // within 0.02 of the cube
  info.contact = 0.2;
  oracle.SelectAction(info, a);
  EXPECT_EQ(oracle.phase(), 3);
  EXPECT_EQ(a[4], 1);  // close
  info.contact = 0.6;  // grasped, still low
  oracle.SelectAction(info, a);
  EXPECT_EQ(oracle.phase(), 4);
  EXPECT_EQ(a[2], 1);  // up toward z 0.36
  info.pinch_pos = {0.45, -0.1, 0.17};
  info.cube_pos[0] = {0.45, -0.1, 0.16};
  oracle.SelectAction(info, a);
  EXPECT_EQ(oracle.phase(), 5);  // above the target
  EXPECT_LT(a[0], 0);
  EXPECT_GT(a[1], 0);
  info.pinch_pos = {0.36, 0.19, 0.2};
  info.cube_pos[0] = {0.36, 0.19, 0.19};  // xy at the target, high
  oracle.SelectAction(info, a);
  EXPECT_EQ(oracle.phase(), 6);
  EXPECT_EQ(a[4], 1);
  info.cube_pos[0] = {0.35, 0.2, 0.03};  // within 0.02 of the target
  info.pinch_pos = {0.35, 0.2, 0.03};
  oracle.SelectAction(info, a);
  EXPECT_EQ(oracle.phase(), 7);  // release
  EXPECT_EQ(a[4], -1);
  info.contact = 0.05;  // open
  oracle.SelectAction(info, a);
  EXPECT_EQ(oracle.phase(), 8);
  EXPECT_EQ(a[2], 1);
  info.pinch_pos = {0.35, 0.2, 0.2};
  oracle.SelectAction(info, a);
  EXPECT_EQ(oracle.phase(), 9);
  EXPECT_FALSE(oracle.done());
  info.pinch_pos = oracle.final_pos();
  oracle.SelectAction(info, a);
  EXPECT_TRUE(oracle.done());
  for (double v : a) {
    EXPECT_GE(v, -1);
    EXPECT_LE(v, 1);
  }
}

TEST(ManipMarkovOracle, ShapeDiffStretchesShortMoves) {
  ManipMarkovOracle oracle(DefaultMarkovOptions(tasks::ManipFamily::kCube));
  ManipInfo info = CubeInfo();
  info.pinch_pos = {0.45 - 0.003, -0.1 + 0.004, 0.2};  // 5 mm from the hover point, in xy
  Rng rng(2);
  oracle.Reset(info, rng);
  double a[5];
  oracle.SelectAction(info, a);
  EXPECT_EQ(oracle.phase(), 2);  // xy aligned already: down to the cube
  info.pinch_pos = {0.45 - 0.1, -0.1, 0.2};
  oracle.SelectAction(info, a);
  EXPECT_EQ(oracle.phase(), 1);
  // |(0.1, 0, 0)| = 0.1 < 0.4: stretched to 0.4, times 5 = 2 -> 1; z 0 stays 0.
  EXPECT_EQ(a[0], 1.0);
  EXPECT_NEAR(a[2], 0.0, 1e-12);
  info.pinch_pos = {0.45 - 0.5, -0.1, 0.2};  // 0.5 m: not stretched, 2.5 -> 1
  oracle.SelectAction(info, a);
  EXPECT_EQ(a[0], 1.0);
  info.pinch_pos = {0.45 - 0.06, -0.1 - 0.4, 0.2};  // long: (0.06, 0.4) * 5 = (0.3, 2)
  oracle.SelectAction(info, a);
  EXPECT_NEAR(a[0], 0.3, 1e-12);
  EXPECT_EQ(a[1], 1.0);
}

TEST(ManipMarkovOracle, StepLimitsEndTheSubtask) {
  struct Case {
    ManipTarget target;
    int limit;
  };
  for (const Case c : {Case{ManipTarget::kCube, 200}, Case{ManipTarget::kButton, 100},
                       Case{ManipTarget::kDrawer, 75}, Case{ManipTarget::kWindow, 75}}) {
    ManipMarkovOracle oracle(DefaultMarkovOptions(tasks::ManipFamily::kScene));
    ManipInfo info = CubeInfo();
    info.target = c.target;
    info.drawer_handle = {0.33, -0.24, 0.08};
    info.target_drawer_handle = {0.33, -0.08, 0.08};
    info.window_handle = {0.286, 0.225, 0.237};
    info.target_window_handle = {0.486, 0.225, 0.237};
    info.target_button_top = {0.58, 0.05, 0.12};
    info.button_state[0] = 0;
    info.target_button_state = 1;
    Rng rng(3);
    oracle.Reset(info, rng);
    EXPECT_EQ(oracle.max_steps(), c.limit);
    double a[5];
    for (int i = 0; i < c.limit - 1; ++i) oracle.SelectAction(info, a);
    EXPECT_FALSE(oracle.done());
    oracle.SelectAction(info, a);
    EXPECT_TRUE(oracle.done());
  }
}

TEST(ManipMarkovOracle, ButtonPhasesAndThePuzzleGrip) {
  for (int puzzle = 0; puzzle < 2; ++puzzle) {
    ManipMarkovOracle oracle(
        DefaultMarkovOptions(puzzle ? tasks::ManipFamily::kPuzzle : tasks::ManipFamily::kScene));
    ManipInfo info;
    info.pinch_pos = {0.4, 0.0, 0.25};
    info.target = ManipTarget::kButton;
    info.buttons = 2;
    info.target_button = 1;
    info.target_button_top = {0.58, 0.05, 0.1212};
    info.button_state[1] = 0;
    info.target_button_state = 1;
    Rng rng(4);
    oracle.Reset(info, rng);
    double a[5];
    oracle.SelectAction(info, a);
    EXPECT_EQ(oracle.phase(), 1);
    EXPECT_EQ(a[4], 1);
    info.pinch_pos = {0.58, 0.06, 0.18};
    oracle.SelectAction(info, a);
    EXPECT_EQ(oracle.phase(), 2);  // press toward top - 0.022
    EXPECT_EQ(a[2], -1);
    info.button_state[1] = 1;
    info.pinch_pos = {0.58, 0.05, 0.1};
    oracle.SelectAction(info, a);
    EXPECT_EQ(oracle.phase(), 3);
    EXPECT_EQ(a[2], 1);
    EXPECT_EQ(a[4], puzzle ? 1 : -1);
    info.pinch_pos = {0.58, 0.05, 0.2};
    oracle.SelectAction(info, a);
    EXPECT_EQ(oracle.phase(), 4);
    EXPECT_EQ(a[4], puzzle ? 1 : -1);
  }
}

TEST(ManipMarkovOracle, DrawerAndWindowPhases) {
  for (int window = 0; window < 2; ++window) {
    ManipMarkovOracle oracle(DefaultMarkovOptions(tasks::ManipFamily::kScene));
    ManipInfo info;
    info.pinch_pos = {0.4, 0.0, 0.3};
    info.target = window ? ManipTarget::kWindow : ManipTarget::kDrawer;
    const Vec3 handle = window ? Vec3{0.286, 0.225, 0.237} : Vec3{0.33, -0.24, 0.08};
    const Vec3 target = window ? Vec3{0.486, 0.225, 0.237} : Vec3{0.33, -0.08, 0.08};
    (window ? info.window_handle : info.drawer_handle) = handle;
    (window ? info.target_window_handle : info.target_drawer_handle) = target;
    Rng rng(5);
    oracle.Reset(info, rng);
    if (window) {
      EXPECT_GE(oracle.final_pos()[2], 0.3);
    }
    double a[5];
    oracle.SelectAction(info, a);
    EXPECT_EQ(oracle.phase(), 1);
    EXPECT_EQ(a[4], -1);
    info.pinch_pos = {handle[0] + 0.01, handle[1], handle[2] + 0.1};
    oracle.SelectAction(info, a);
    EXPECT_EQ(oracle.phase(), 2);
    info.pinch_pos = {handle[0] + 0.01, handle[1], handle[2] + 0.01};
    oracle.SelectAction(info, a);
    EXPECT_EQ(oracle.phase(), 3);
    EXPECT_EQ(a[4], window ? 1 : -1);  // the window is dragged closed-handed, the drawer open
    if (window) {
      EXPECT_EQ(a[0], 1);
    } else {
      EXPECT_EQ(a[1], 1);
    }
    (window ? info.window_handle : info.drawer_handle) = target;
    info.pinch_pos = {target[0], target[1], target[2] + 0.01};
    oracle.SelectAction(info, a);
    EXPECT_EQ(oracle.phase(), 4);
    EXPECT_EQ(a[2], 1);
    info.pinch_pos = {target[0], target[1], window ? 0.29 : 0.19};
    oracle.SelectAction(info, a);
    EXPECT_EQ(oracle.phase(), 5);
    info.pinch_pos = oracle.final_pos();
    oracle.SelectAction(info, a);
    EXPECT_TRUE(oracle.done());
  }
}

}  // namespace
}  // namespace dfc::actor
