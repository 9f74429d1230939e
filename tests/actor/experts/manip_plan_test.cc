// The play oracle's plan (actor/experts/manip_plan.h, manip_keyframes.h, manip_plan_oracle.h):
// the Gaussian noise filter and its reflecting edges, the interpolation, the symmetric yaw and
// the screw midpoint, each subtask's keyframe times and grasp schedule, and the action rule.
#include "actor/experts/manip_plan.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <vector>

#include "actor/experts/manip_keyframes.h"
#include "actor/experts/manip_plan_oracle.h"

namespace dfc::actor {
namespace {

TEST(GaussianTaps, FiveTapsOfSigmaHalfSumToOne) {
  const std::vector<double> taps = GaussianTaps(0.5);
  ASSERT_EQ(taps.size(), 5u);  // radius int(4 * 0.5 + 0.5) = 2
  EXPECT_NEAR(std::accumulate(taps.begin(), taps.end(), 0.0), 1.0, 1e-12);
  // exp(-k^2 / (2 sigma^2)) normalised: 0.000264, 0.1065, 0.7866 (scipy's gaussian_filter1d).
  EXPECT_NEAR(taps[0], 0.00026386, 1e-7);
  EXPECT_NEAR(taps[1], 0.10645077, 1e-7);
  EXPECT_NEAR(taps[2], 0.78657073, 1e-7);
  EXPECT_DOUBLE_EQ(taps[3], taps[1]);
  EXPECT_DOUBLE_EQ(taps[4], taps[0]);
  EXPECT_EQ(GaussianTaps(1.0).size(), 9u);
}

TEST(SmoothReflect, EdgesReflectWithTheEdgeSampleRepeated) {
  const std::vector<double> taps = GaussianTaps(0.5);
  // Constant in, constant out (nothing leaks out at the ends).
  std::vector<double> in(7, 2.5), out(7);
  SmoothReflect(in.data(), 7, 1, taps, out.data());
  for (double v : out) EXPECT_NEAR(v, 2.5, 1e-12);
  // An impulse on the first sample: reflect (d c b a | a b c d) counts it twice there, once
  // through index -1; zero padding would give taps[2] only, mirror (no repeat) taps[2] too.
  std::fill(in.begin(), in.end(), 0.0);
  in[0] = 1;
  SmoothReflect(in.data(), 7, 1, taps, out.data());
  EXPECT_NEAR(out[0], taps[1] + taps[2], 1e-12);
  EXPECT_NEAR(out[1], taps[1] + taps[0], 1e-12);  // index -1 of sample 1 is 0 -> reflected in[0]
  // A ramp: at i = 0 the window reads in[1], in[0], in[0], in[1], in[2].
  for (int i = 0; i < 7; ++i) in[i] = i;
  SmoothReflect(in.data(), 7, 1, taps, out.data());
  EXPECT_NEAR(out[0], taps[0] * 1 + taps[3] * 1 + taps[4] * 2, 1e-12);
  EXPECT_NEAR(out[3], 3.0, 1e-12);  // symmetric taps leave a ramp's interior alone
  EXPECT_NEAR(out[6], taps[0] * 4 + taps[1] * 5 + taps[2] * 6 + taps[3] * 6 + taps[4] * 5, 1e-12);
  // Strided columns (the plan filters each of its 5 columns in place of a row-major buffer).
  std::vector<double> two(14), two_out(14);
  for (int i = 0; i < 7; ++i) {
    two[2 * i] = i;
    two[2 * i + 1] = -i;
  }
  SmoothReflect(two.data() + 1, 7, 2, taps, two_out.data() + 1);
  EXPECT_NEAR(two_out[1], -out[0], 1e-12);
}

TEST(Yaw, WrapsAndSymmetricYaw) {
  EXPECT_NEAR(WrapPi(3 * M_PI / 2), -M_PI / 2, 1e-12);
  EXPECT_NEAR(WrapPi(M_PI), M_PI, 1e-12);
  EXPECT_NEAR(WrapPi(-M_PI), M_PI, 1e-12);
  EXPECT_NEAR(Yaw2Pi(-0.5), 2 * M_PI - 0.5, 1e-12);
  EXPECT_NEAR(Yaw2Pi(7.0), 7.0 - 2 * M_PI, 1e-12);
  // A cube at 1.6 rad looks the same at 1.6 - pi/2 = 0.029, nearest an effector at 0.1.
  EXPECT_NEAR(SymmetricYaw(0.1, 1.6, 4), 1.6 - M_PI / 2, 1e-12);
  // A handle only every half turn: 1.6 (1.5 away from 0.1) beats 1.6 - pi (1.64 away).
  EXPECT_NEAR(SymmetricYaw(0.1, 1.6, 2), 1.6, 1e-12);
  EXPECT_NEAR(SymmetricYaw(6.0, 0.2, 4), 0.2 + 2 * M_PI, 1e-12);
}

TEST(ScrewMidpoint, HalvesTheRelativeMotion) {
  Keyframe a, b;
  a.pos = {0.3, -0.1, 0.2};
  a.yaw = 0.4;
  b.pos = {0.5, 0.2, 0.3};
  b.yaw = 0.4;
  Keyframe m = ScrewMidpoint(a, b);  // same yaw: the plain midpoint
  EXPECT_NEAR(m.pos[0], 0.4, 1e-12);
  EXPECT_NEAR(m.pos[1], 0.05, 1e-12);
  EXPECT_NEAR(m.pos[2], 0.25, 1e-12);
  EXPECT_NEAR(m.yaw, 0.4, 1e-12);
  b.yaw = 0.4 + M_PI / 2;
  m = ScrewMidpoint(a, b);
  EXPECT_NEAR(m.yaw, 0.4 + M_PI / 4, 1e-12);
  // a -> m and m -> b are the same motion in their own frames (a screw's two halves).
  auto relative = [](const Keyframe& from, const Keyframe& to) {
    const double c = std::cos(from.yaw), s = std::sin(from.yaw);
    const double dx = to.pos[0] - from.pos[0], dy = to.pos[1] - from.pos[1];
    return std::array<double, 3>{c * dx + s * dy, -s * dx + c * dy, to.yaw - from.yaw};
  };
  const auto first = relative(a, m), second = relative(m, b);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(first[i], second[i], 1e-12) << i;
  EXPECT_GT(std::abs(m.pos[0] - 0.4) + std::abs(m.pos[1] - 0.05), 1e-3);  // not the plain one
}

TEST(SamplePlan, LinearPositionAndGraspGeodesicYaw) {
  Keyframe k[3];
  k[0].t = 0;
  k[0].pos = {0.3, 0.0, 0.2};
  k[0].yaw = 3.0;
  k[1].t = 0.4;
  k[1].pos = {0.5, 0.2, 0.1};
  k[1].yaw = -3.1;  // 0.183 rad further round, across +-pi
  k[1].grasp = 1;
  k[2].t = 1.0;
  k[2].pos = {0.5, 0.2, 0.3};
  k[2].yaw = -3.1 + 2 * M_PI;  // the same rotation
  k[2].grasp = 1;
  ManipPlan::Row r = SamplePlan(k, 3, 0.0);
  EXPECT_NEAR(r[0], 0.3, 1e-12);
  EXPECT_NEAR(r[3], 3.0, 1e-12);
  r = SamplePlan(k, 3, 0.2);
  EXPECT_NEAR(r[0], 0.4, 1e-12);
  EXPECT_NEAR(r[1], 0.1, 1e-12);
  EXPECT_NEAR(r[2], 0.15, 1e-12);
  EXPECT_NEAR(r[4], 0.5, 1e-12);
  EXPECT_NEAR(r[3], 3.0 + (2 * M_PI - 6.1) / 2, 1e-12);  // the short way, not through 0
  r = SamplePlan(k, 3, 0.7);
  EXPECT_NEAR(r[2], 0.2, 1e-12);
  EXPECT_NEAR(r[3], WrapPi(-3.1), 1e-12);  // no turn between equal rotations
  EXPECT_NEAR(r[4], 1.0, 1e-12);
}

TEST(ManipPlan, RowsEveryControlStepAndSmoothedNoise) {
  Keyframe k[2];
  k[1].t = 0.5;
  k[1].pos = {0.5, 0, 0};
  Rng rng(1);
  ManipPlan plan;
  plan.Build(k, 2, 0.0, 0.5, rng);
  // t = 0, 0.05, ..., 0.45, and once more: ten float additions of 0.05 stop just short of 0.5,
  // in OGBench's `t += dt` loop as in ours.
  ASSERT_EQ(plan.size(), 11);
  for (int i = 0; i < plan.size(); ++i) EXPECT_NEAR(plan.row(i)[0], 0.05 * i, 1e-12);

  // A long still plan: the noise alone. Per column std = noise * scale * sqrt(sum taps^2)
  // (0.8008 for sigma 0.5), lag-1 autocorrelation sum t_k t_k+1 / sum t_k^2 = 0.2612. 20000
  // rows: the std's relative standard error is 0.5 %, the autocorrelation's about 0.007; the
  // tolerances are 3 % and 0.03.
  k[1].t = 1000.0;
  k[1].pos = {0, 0, 0};
  plan.Build(k, 2, 0.1, 0.5, rng);
  const int n = plan.size();
  ASSERT_GE(n, 20000);  // 20000 or 20001 with the accumulated float steps
  const double scale[5] = {0.05, 0.05, 0.05, 0.3, 1.0};
  for (int j = 0; j < 5; ++j) {
    double ss = 0, lag = 0;
    for (int i = 0; i < n; ++i) ss += plan.row(i)[j] * plan.row(i)[j];
    for (int i = 0; i + 1 < n; ++i) lag += plan.row(i)[j] * plan.row(i + 1)[j];
    const double sd = std::sqrt(ss / n);
    EXPECT_NEAR(sd / (0.1 * scale[j] * 0.800848), 1.0, 0.03) << "column " << j;
    EXPECT_NEAR(lag / ss, 0.2612, 0.03) << "column " << j;
  }
}

ManipInfo CubeInfo() {
  ManipInfo info;
  info.pinch_pos = {0.4, 0.1, 0.3};
  info.yaw = 0.2;
  info.opening = 0.1;
  info.time = 3.0;
  info.cubes = 2;
  info.cube_pos[1] = {0.45, -0.1, 0.02};
  info.cube_yaw[1] = 1.7;
  info.target = ManipTarget::kCube;
  info.target_cube = 1;
  info.target_cube_pos = {0.35, 0.2, 0.02};
  info.target_cube_yaw = 4.0;
  return info;
}

TEST(CubeKeyframes, TimesGraspsAndPoses) {
  const ManipInfo info = CubeInfo();
  const ArmBounds bounds = ManipArmBounds(tasks::ManipFamily::kCube);
  // Nominal cumulative times for dt 0.4 (cube_plan.py), each but the first jittered U(+-0.08).
  const double nominal[11] = {0, 0.4, 1.0, 1.4, 1.8, 2.2, 2.6, 3.2, 3.6, 4.0, 4.4};
  const double grasp[11] = {0, 0, 0, 1, 1, 1, 1, 1, 0, 0, 0};
  double sum_dev = 0, sum_dev2 = 0, max_dev = 0;
  int draws = 0;
  for (std::uint64_t seed = 0; seed < 300; ++seed) {
    Rng rng(seed);
    const Keyframes f = CubeKeyframes(info, bounds, 0.4, rng);
    ASSERT_EQ(f.count, 11);
    EXPECT_EQ(f.k[0].t, 0.0);
    for (int i = 0; i < 11; ++i) {
      EXPECT_EQ(f.k[i].grasp, grasp[i]) << i;
      if (i == 0) continue;
      const double dev = f.k[i].t - nominal[i];
      EXPECT_LE(std::abs(dev), 0.08 + 1e-12) << i;
      EXPECT_GT(f.k[i].t, f.k[i - 1].t);
      sum_dev += dev;
      sum_dev2 += dev * dev;
      max_dev = std::max(max_dev, std::abs(dev));
      ++draws;
    }
    const Keyframe& pick = f.k[kCubePick];
    EXPECT_EQ(pick.pos[0], 0.45);
    EXPECT_GE(pick.pos[2] - 0.02, 0.1);
    EXPECT_LE(pick.pos[2] - 0.02, 0.2);
    EXPECT_EQ(f.k[kCubePickStart].pos, info.cube_pos[1]);
    EXPECT_EQ(f.k[kCubePickEnd].pos, info.cube_pos[1]);
    EXPECT_EQ(f.k[kCubePostpick].pos, pick.pos);
    EXPECT_EQ(f.k[kCubePlaceStart].pos, info.target_cube_pos);
    EXPECT_EQ(f.k[kCubePostplace].pos, f.k[kCubePlace].pos);
    // The cube's yaw nearest the gripper's (0.2): 1.7 - pi/2 = 0.129.
    EXPECT_NEAR(f.k[kCubePickStart].yaw, 1.7 - M_PI / 2, 1e-12);
    // The goal's nearest the grasp yaw: 4.0 - pi = 0.858 vs 4.0 - 3 pi / 2 = -0.712.
    EXPECT_NEAR(f.k[kCubePlaceStart].yaw, 4.0 - M_PI, 1e-12);
    const Keyframe& clear = f.k[kCubeClearance];
    EXPECT_GE(clear.pos[2], 0.3);
    EXPECT_LE(clear.pos[2], 0.5);
    const Keyframe mid = ScrewMidpoint(f.k[kCubePostpick], f.k[kCubePlace]);
    EXPECT_LE(std::abs(clear.pos[0] - mid.pos[0]), 0.1);
    EXPECT_LE(std::abs(clear.pos[1] - mid.pos[1]), 0.1);
    for (int i = 0; i < 3; ++i) {
      EXPECT_GE(f.k[kCubeFinal].pos[i], bounds.lo[i]);
      EXPECT_LE(f.k[kCubeFinal].pos[i], bounds.hi[i]);
    }
  }
  // The jitter is uniform on +-0.08: mean 0, std 0.08 / sqrt(3) = 0.0462 (3000 draws: tolerance
  // 0.004 on the mean, 0.003 on the std, about 5 standard errors each).
  const double mean = sum_dev / draws;
  EXPECT_NEAR(mean, 0.0, 0.004);
  EXPECT_NEAR(std::sqrt(sum_dev2 / draws - mean * mean), 0.08 / std::sqrt(3.0), 0.003);
  EXPECT_GT(max_dev, 0.075);
}

TEST(ButtonKeyframes, PressScheduleTheYawQuirkAndThePuzzleGrip) {
  ManipInfo info;
  info.pinch_pos = {0.4, 0.0, 0.25};
  info.target = ManipTarget::kButton;
  info.target_button_top = {0.525, 0.1, 0.1254};
  const ArmBounds bounds = ManipArmBounds(tasks::ManipFamily::kPuzzle);
  Rng rng(3);
  Keyframes f = ButtonKeyframes(info, bounds, 0.4, false, rng);
  ASSERT_EQ(f.count, 5);
  EXPECT_NEAR(f.k[1].pos[2], 0.1254 + 0.06, 1e-12);
  EXPECT_NEAR(f.k[2].pos[2], 0.1254 - 0.025, 1e-12);
  EXPECT_EQ(f.k[3].pos, f.k[1].pos);
  EXPECT_EQ(f.k[1].yaw, 0.525);  // OGBench's: the button pose's yaw is the top's x
  const double d = std::sqrt(0.125 * 0.125 + 0.1 * 0.1 + (0.1854 - 0.25) * (0.1854 - 0.25));
  const double nominal[5] = {0, 0.4 * (0.5 + 4 * d), 0, 0, 0};
  EXPECT_NEAR(f.k[1].t, nominal[1], 0.04 + 1e-12);
  EXPECT_NEAR(f.k[2].t - f.k[1].t, 0.32, 0.08 + 1e-12);
  EXPECT_NEAR(f.k[4].t - f.k[3].t, 0.5, 0.08 + 1e-12);
  const double scene_grasp[5] = {0, 1, 1, 1, 0};
  for (int i = 0; i < 5; ++i) EXPECT_EQ(f.k[i].grasp, scene_grasp[i]) << i;
  f = ButtonKeyframes(info, bounds, 0.4, true, rng);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(f.k[i].grasp, 1.0) << i;
  for (int i = 0; i < 3; ++i) {
    EXPECT_GE(f.k[4].pos[i], bounds.lo[i]);
    EXPECT_LE(f.k[4].pos[i], bounds.hi[i]);
  }
  EXPECT_LE(f.k[4].pos[2], 0.25);  // puzzle's arm bounds stay low
}

TEST(HandleKeyframes, DrawerAndWindow) {
  ManipInfo info;
  info.pinch_pos = {0.4, 0.0, 0.25};
  info.yaw = 3.0;
  info.drawer_handle = {0.33, -0.2, 0.08};
  info.drawer_handle_yaw = 0.0;
  info.target_drawer_handle = {0.33, -0.08, 0.08};
  info.window_handle = {0.3, 0.225, 0.237};
  info.window_handle_yaw = M_PI / 2;
  info.target_window_handle = {0.45, 0.225, 0.237};
  const ArmBounds bounds = ManipArmBounds(tasks::ManipFamily::kScene);
  const double grasp[8] = {0, 0, 0, 1, 1, 0, 0, 0};
  const double nominal[8] = {0, 0.4, 0.6, 0.8, 1.0, 1.2, 1.4, 1.8};
  for (int window = 0; window < 2; ++window) {
    Rng rng(5);
    const Keyframes f =
        window ? WindowKeyframes(info, bounds, 0.4, rng) : DrawerKeyframes(info, bounds, 0.4, rng);
    ASSERT_EQ(f.count, 8);
    const Vec3& handle = window ? info.window_handle : info.drawer_handle;
    const Vec3& target = window ? info.target_window_handle : info.target_drawer_handle;
    EXPECT_NEAR(f.k[1].pos[2], handle[2] + (window ? 0.06 : 0.12), 1e-12);
    EXPECT_EQ(f.k[2].pos, handle);
    EXPECT_EQ(f.k[4].pos, target);
    EXPECT_NEAR(f.k[6].pos[2], target[2] + (window ? 0.06 : 0.12), 1e-12);
    for (int i = 0; i < 8; ++i) {
      EXPECT_EQ(f.k[i].grasp, grasp[i]) << i;
      EXPECT_NEAR(f.k[i].t, nominal[i], 0.04 + 1e-12) << i;
    }
    // The handle's yaw nearest the gripper's 3.0 on half turns: drawer 0 -> pi, window pi/2 ->
    // 3 pi / 2 (4.71) or pi / 2 (1.57): 1.71 vs 1.43 away, so pi / 2.
    EXPECT_NEAR(f.k[2].yaw, window ? M_PI / 2 : M_PI, 1e-12);
    EXPECT_EQ(f.k[4].yaw, f.k[2].yaw);
  }
}

TEST(ManipPlanOracle, ActsOnTheRowOfTheElapsedTimeAndIsDoneAtTheLast) {
  ManipPlanOptions o = DefaultPlanOptions(tasks::ManipFamily::kCube);
  o.noise = 0;
  ManipPlanOracle oracle(o);
  ManipInfo info = CubeInfo();
  Rng rng(11);
  oracle.Reset(info, rng);
  EXPECT_FALSE(oracle.done());
  const int n = oracle.plan().size();
  ASSERT_GT(n, 80);  // 4.4 +- 0.08 s of 0.05 s rows
  double a[5];
  // At the reset pose the first row is where the gripper already is: nothing to do.
  oracle.SelectAction(info, a);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(a[i], i == 4 ? -0.1 : 0.0, 1e-9) << i;
  // Row idx = floor((time - t_reset + 1e-7) / 0.05); the action is (row - state) / scale.
  info.time = 3.0 + 10 * 0.05;  // 1e-7 keeps float steps from landing one row early
  info.pinch_pos = {0.44, -0.09, 0.2};
  info.yaw = 0.1;
  info.opening = 0.3;
  oracle.SelectAction(info, a);
  const ManipPlan::Row& r = oracle.plan().row(10);
  const double state[5] = {0.44, -0.09, 0.2, 0.1, 0.3};
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(a[i], std::clamp((r[i] - state[i]) / kManipActionScale[i], -1.0, 1.0), 1e-9);
  }
  // Far from the plan: clipped to [-1, 1].
  info.pinch_pos = {0.0, 0.0, 1.0};
  oracle.SelectAction(info, a);
  EXPECT_EQ(a[0], 1.0);
  EXPECT_EQ(a[2], -1.0);
  // The yaw difference is not wrapped (OGBench's): a gripper at -3.1 toward a row near 0.13
  // asks for +3.23 rad, clipped at +1 (wrapped, it would be -3.05: a turn the other way).
  info.yaw = -3.1;
  oracle.SelectAction(info, a);
  EXPECT_EQ(a[3], 1.0);
  EXPECT_FALSE(oracle.done());
  info.time = 3.0 + (n - 2) * 0.05;
  oracle.SelectAction(info, a);
  EXPECT_FALSE(oracle.done());
  info.time = 3.0 + (n - 1) * 0.05;
  oracle.SelectAction(info, a);
  EXPECT_TRUE(oracle.done());
  info.time = 3.0 + (n + 30) * 0.05;  // past the end: still the last row
  info.pinch_pos = {oracle.plan().row(n - 1)[0], oracle.plan().row(n - 1)[1],
                    oracle.plan().row(n - 1)[2]};
  oracle.SelectAction(info, a);
  EXPECT_NEAR(a[0], 0.0, 1e-9);
  // A new Reset starts the next plan at the current time.
  info.target = ManipTarget::kButton;
  info.target_button_top = {0.5, 0.05, 0.12};
  oracle.Reset(info, rng);
  EXPECT_FALSE(oracle.done());
  EXPECT_EQ(oracle.keyframes().count, 5);
}

TEST(ManipPlanOracle, SamePlanForTheSameSeed) {
  ManipPlanOracle a(DefaultPlanOptions(tasks::ManipFamily::kCube));
  ManipPlanOracle b(DefaultPlanOptions(tasks::ManipFamily::kCube));
  Rng r1(42), r2(42);
  a.Reset(CubeInfo(), r1);
  b.Reset(CubeInfo(), r2);
  ASSERT_EQ(a.plan().size(), b.plan().size());
  for (int i = 0; i < a.plan().size(); ++i) EXPECT_EQ(a.plan().row(i), b.plan().row(i));
}

}  // namespace
}  // namespace dfc::actor
