// The manipulation data collector (actor/experts/manip_collector.h) on the real MuJoCo arm: the
// cubes stay between the walls and above the floor, play data moves and lifts cubes, the stored
// rows are OGBench's (pre-step state, terminals on the last step only, actions clipped), the
// noisy kind adds N(0, (xi, xi, xi, 3 xi, 10 xi)), the first action after a subtask switch is
// chosen from the previous step's info, and the data is the same for 1 and 2 threads.
#include "actor/experts/manip_collector.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "common/tasks/lights_out.h"
#include "common/tasks/manip_tasks.h"

namespace dfc::actor {
namespace {

const tasks::ManipLayout& Layout(const char* scene) {
  const tasks::ManipLayout* l = tasks::FindManipLayout(scene);
  EXPECT_NE(l, nullptr) << scene;
  return *l;
}

ManipData Collect(const tasks::ManipLayout& layout, ManipCollectOptions o) {
  auto factory = ManipCollectionEnvFactory(layout, o.episode_steps);
  EXPECT_TRUE(factory.ok()) << factory.status().message();
  auto data = CollectManipData(layout, *factory, o);
  EXPECT_TRUE(data.ok()) << data.status().message();
  return std::move(*data);
}

// cube-double play, as OGBench collects it (1001 steps per episode), on 2 threads;
// DFC_MANIP_EPISODES overrides the 4 episodes (for measuring the rates on more).
TEST(ManipCollector, CubeDoublePlayData) {
  const char* env_episodes = std::getenv("DFC_MANIP_EPISODES");
  const int episodes = env_episodes != nullptr ? std::atoi(env_episodes) : 4;
  ManipCollectOptions o;
  o.episodes = episodes;
  o.seed = 7;
  o.threads = 2;
  const ManipData data = Collect(Layout("cube-double"), o);
  const OgbenchEpisodes& raw = data.raw;

  // OGBench's rows: terminals on the last step only, actions in [-1, 1], no button states.
  ASSERT_EQ(raw.rows(), episodes * 1001);
  EXPECT_EQ(raw.obs_dim, 37);
  EXPECT_EQ(raw.qpos_dim, 28);
  EXPECT_EQ(raw.qvel_dim, 26);
  EXPECT_EQ(raw.observations.size(), raw.rows() * 37u);
  EXPECT_TRUE(data.button_states.empty());
  for (std::int64_t r = 0; r < raw.rows(); ++r) {
    ASSERT_EQ(raw.terminals[r], (r + 1) % 1001 == 0 ? 1 : 0) << r;
  }
  for (float a : raw.actions) {
    ASSERT_GE(a, -1.0f);
    ASSERT_LE(a, 1.0f);
  }
  // The stored qpos is the state before the row's action: the observation's arm joints
  // (obs 0..5) are qpos 0..5 of the same row.
  for (std::int64_t r = 0; r < raw.rows(); r += 97) {
    for (int j = 0; j < 6; ++j) ASSERT_EQ(raw.observations[r * 37 + j], raw.qpos[r * 28 + j]);
  }
  // Several subtasks per episode (a plan is about 4.4 s = 88 steps).
  EXPECT_GE(data.subtasks, episodes * 8);

  // The cubes stay between the walls and above the floor. The walls' inner faces: x 0.223 ..
  // 0.627, y -0.377 .. 0.377; a cube's centre stays a half side (0.02) inside them and above
  // the floor. Tolerance 3 mm against the walls and 1 cm into the floor: the closed gripper
  // pressing on a cube as it tips over pushes it up to 5 mm into the soft floor contact (seed 7,
  // 12 episodes: centre z 0.0150).
  const double tol = 0.003, floor_tol = 0.01;
  double lowest = 1;
  for (std::int64_t r = 0; r < raw.rows(); ++r) {
    for (int c = 0; c < 2; ++c) {
      const float* p = &raw.qpos[r * 28 + 14 + 7 * c];
      ASSERT_GE(p[0], 0.223 + 0.02 - tol) << "row " << r << " cube " << c;
      ASSERT_LE(p[0], 0.627 - 0.02 + tol) << "row " << r << " cube " << c;
      ASSERT_GE(p[1], -0.377 + 0.02 - tol) << "row " << r << " cube " << c;
      ASSERT_LE(p[1], 0.377 - 0.02 + tol) << "row " << r << " cube " << c;
      ASSERT_GE(p[2], 0.02 - floor_tol) << "row " << r << " cube " << c;
      lowest = std::min(lowest, static_cast<double>(p[2]));
    }
  }
  std::printf("lowest cube centre %.4f m (resting: 0.02)\n", lowest);

  // Play data moves a cube in most episodes and lifts one in many.
  int moved = 0, lifted = 0;
  for (int e = 0; e < episodes; ++e) {
    bool m = false, l = false;
    for (int c = 0; c < 2; ++c) {
      const float* start = &raw.qpos[(e * 1001) * 28 + 14 + 7 * c];
      for (int t = 0; t < 1001; ++t) {
        const float* p = &raw.qpos[(e * 1001 + t) * 28 + 14 + 7 * c];
        if (std::hypot(p[0] - start[0], p[1] - start[1]) > 0.05) m = true;
        if (p[2] > 0.06) l = true;  // 4 cm off the floor (a stacked cube sits at 0.06)
      }
    }
    moved += m;
    lifted += l;
  }
  std::printf("cube-double play, %d episodes: a cube moved > 5 cm in %d, lifted > 4 cm in %d\n",
              episodes, moved, lifted);
  EXPECT_GE(moved, episodes * 3 / 4);  // most
  EXPECT_GE(lifted, episodes / 2);     // many
}

// Row t's stored button states are those before its action: they match row t's observation
// (one-hot(state) per button at obs 0, 1 of the button's 4-float block).
void ExpectButtonStatesMatchObs(const ManipData& data, int button_obs_offset) {
  const OgbenchEpisodes& raw = data.raw;
  for (std::int64_t r = 0; r < raw.rows(); ++r) {
    for (int b = 0; b < data.buttons; ++b) {
      const std::int64_t s = data.button_states[r * data.buttons + b];
      ASSERT_TRUE(s == 0 || s == 1);
      const float* onehot = &raw.observations[r * raw.obs_dim + button_obs_offset + 4 * b];
      ASSERT_EQ(onehot[s], 1.0f) << "row " << r << " button " << b;
      ASSERT_EQ(onehot[1 - s], 0.0f) << "row " << r << " button " << b;
    }
  }
}

TEST(ManipCollector, PuzzleButtonStatesChangeOnlyByTheLightsOutRule) {
  ManipCollectOptions o;
  o.episodes = 2;
  o.episode_steps = 400;
  o.seed = 9;
  o.threads = 2;
  const tasks::ManipLayout& layout = Layout("puzzle-3x3");
  const ManipData data = Collect(layout, o);
  ASSERT_EQ(data.buttons, 9);
  ASSERT_EQ(data.button_states.size(), 800u * 9);
  ExpectButtonStatesMatchObs(data, 19);
  // Between consecutive rows of an episode the states differ by nothing or by one press: the
  // button and its grid neighbours.
  int presses = 0;
  for (int e = 0; e < o.episodes; ++e) {
    for (int t = 0; t + 1 < o.episode_steps; ++t) {
      const std::int64_t* a = &data.button_states[(e * o.episode_steps + t) * 9];
      const std::int64_t* b = a + 9;
      bool same = true;
      for (int i = 0; i < 9; ++i) same = same && a[i] == b[i];
      if (same) continue;
      bool one_press = false;
      for (int p = 0; p < 9 && !one_press; ++p) {
        std::int64_t pressed[9];
        std::copy(a, a + 9, pressed);
        tasks::ToggleLightsOut(3, 3, p, pressed);
        one_press = std::equal(pressed, pressed + 9, b);
      }
      EXPECT_TRUE(one_press) << "episode " << e << " step " << t;
      ++presses;
    }
  }
  std::printf("puzzle-3x3 play, 2 x 400 steps: %d presses\n", presses);
  EXPECT_GE(presses, 6);  // the plan oracle presses about one button per 1.5 s (30 steps)
}

TEST(ManipCollector, SceneDataKeepsTheCubeInViewAndTogglesOneButtonAtATime) {
  ManipCollectOptions o;
  o.episodes = 2;
  o.episode_steps = 400;
  o.seed = 2;
  o.threads = 2;
  const ManipData data = Collect(Layout("scene"), o);
  ASSERT_EQ(data.buttons, 2);
  ExpectButtonStatesMatchObs(data, 19 + 9);
  const OgbenchEpisodes& raw = data.raw;
  for (std::int64_t r = 0; r < raw.rows(); ++r) {
    ASSERT_TRUE(SceneCubeHealthy(&raw.qpos[r * 25])) << "row " << r;  // the retried episodes
    if (raw.terminals[r]) continue;
    const std::int64_t* a = &data.button_states[r * 2];
    ASSERT_LE(std::abs(a[2] - a[0]) + std::abs(a[3] - a[1]), 1) << "row " << r;
  }
  std::printf("scene play, 2 x 400 steps: %lld subtasks, %d episodes retried\n",
              static_cast<long long>(data.subtasks), data.retried_episodes);
}

TEST(ManipCollector, SceneHealthCheck) {
  float q[25] = {};
  auto cube = [&](float x, float y, float z) {
    q[14] = x;
    q[15] = y;
    q[16] = z;
    return SceneCubeHealthy(q);
  };
  EXPECT_TRUE(cube(0.4f, 0.0f, 0.02f));
  EXPECT_TRUE(cube(0.4f, 0.289f, 0.02f));
  EXPECT_FALSE(cube(0.4f, 0.29f, 0.02f));     // too far right
  EXPECT_FALSE(cube(0.33f, -0.31f, 0.02f));   // too far left, on the floor
  EXPECT_TRUE(cube(0.33f, -0.31f, 0.066f));   // in the drawer
  EXPECT_FALSE(cube(0.33f, -0.31f, 0.085f));  // above the drawer
  EXPECT_TRUE(cube(0.33f, -0.299f, 0.02f));
}

TEST(ManipCollector, StackProbabilityAndRandomActionsPerFamily) {
  Rng rng(1);
  EXPECT_EQ(SampleStackProbability(Layout("cube-single"), rng), 0.0);
  EXPECT_EQ(SampleStackProbability(Layout("scene"), rng), 0.5);
  EXPECT_EQ(SampleStackProbability(Layout("puzzle-3x3"), rng), 0.5);
  struct Range {
    const char* scene;
    double lo, hi;
  };
  for (const Range r : {Range{"cube-double", 0, 0.25}, Range{"cube-triple", 0.05, 0.35},
                        Range{"cube-quadruple", 0.1, 0.5}}) {
    double lo = 1, hi = 0;
    for (int i = 0; i < 2000; ++i) {
      const double p = SampleStackProbability(Layout(r.scene), rng);
      lo = std::min(lo, p);
      hi = std::max(hi, p);
    }
    EXPECT_GE(lo, r.lo) << r.scene;
    EXPECT_LT(lo, r.lo + 0.01) << r.scene;
    EXPECT_LE(hi, r.hi) << r.scene;
    EXPECT_GT(hi, r.hi - 0.01) << r.scene;
  }
  EXPECT_EQ(DefaultRandomActionProbability(ManipDataKind::kPlay, tasks::ManipFamily::kCube), 0);
  EXPECT_EQ(DefaultRandomActionProbability(ManipDataKind::kNoisy, tasks::ManipFamily::kScene), 0.1);
  EXPECT_EQ(DefaultRandomActionProbability(ManipDataKind::kNoisy, tasks::ManipFamily::kPuzzle),
            0.2);
  EXPECT_EQ(OgbenchManipEpisodes(Layout("cube-double")), 1000);
  EXPECT_EQ(OgbenchManipEpisodes(Layout("cube-triple")), 3000);
  EXPECT_EQ(OgbenchManipEpisodes(Layout("cube-quadruple")), 5000);
  EXPECT_EQ(OgbenchManipEpisodes(Layout("puzzle-4x4")), 1000);
}

TEST(ManipCollector, SameDataForOneAndTwoThreads) {
  ManipCollectOptions o;
  o.episodes = 3;
  o.episode_steps = 120;
  o.seed = 3;
  o.threads = 1;
  const ManipData a = Collect(Layout("cube-single"), o);
  o.threads = 2;
  const ManipData b = Collect(Layout("cube-single"), o);
  EXPECT_EQ(a.raw.observations, b.raw.observations);
  EXPECT_EQ(a.raw.actions, b.raw.actions);
  EXPECT_EQ(a.raw.qpos, b.raw.qpos);
  EXPECT_EQ(a.raw.qvel, b.raw.qvel);
  EXPECT_EQ(a.raw.terminals, b.raw.terminals);
  o.seed = 4;
  const ManipData c = Collect(Layout("cube-single"), o);
  EXPECT_NE(a.raw.actions, c.raw.actions);
}

// Noisy cube-single with a trace of what the oracle saw and chose.
struct NoisyTrace {
  std::vector<ManipInfo> used;         // the info each step's action was chosen from
  std::vector<ManipInfo> next_target;  // at switches: the env's info after SetNewTarget
  std::vector<int> switched, random, episode;
};

TEST(ManipCollector, NoisyActionsAreClippedAndTheNextActionUsesTheStaleInfo) {
  NoisyTrace trace;
  ManipCollectOptions o;
  o.kind = ManipDataKind::kNoisy;
  o.episodes = 2;
  o.episode_steps = 600;
  o.seed = 11;
  o.threads = 1;
  o.trace = [&](const ManipTraceStep& s) {
    trace.used.push_back(*s.info);
    trace.next_target.push_back(s.switched ? *s.next_target : ManipInfo{});
    trace.switched.push_back(s.switched);
    trace.random.push_back(s.random_action);
    trace.episode.push_back(s.episode);
  };
  const ManipData data = Collect(Layout("cube-single"), o);
  const std::vector<float>& act = data.raw.actions;
  // Noise of up to 10 xi = 1 on the gripper and bang-bang oracle actions: unclipped, many
  // stored values would leave [-1, 1]; clipped, many sit exactly on it.
  int on_bound = 0;
  for (float a : act) {
    ASSERT_GE(a, -1.0f);
    ASSERT_LE(a, 1.0f);
    on_bound += std::abs(a) == 1.0f;
  }
  EXPECT_GT(on_bound, static_cast<int>(act.size() / 10));
  // About 10 % random actions (OGBench's p_random 0.1 for cube): 1200 steps, 4 sigma = 0.035.
  int randoms = 0;
  for (int r : trace.random) randoms += r;
  EXPECT_NEAR(randoms / 1200.0, 0.1, 0.035);

  // After a switch at step t the action of t + 1 comes from step t's info: the finished
  // subtask's target. The one after that sees the new target.
  int switches = 0;
  for (std::size_t t = 0; t + 2 < trace.used.size(); ++t) {
    if (!trace.switched[t] || trace.episode[t + 2] != trace.episode[t]) continue;
    const Vec3& old_target = trace.used[t].target_cube_pos;
    const Vec3& new_target = trace.next_target[t].target_cube_pos;
    if (old_target == new_target) continue;  // (never in practice: both are drawn uniformly)
    ++switches;
    EXPECT_EQ(trace.used[t + 1].target_cube_pos, old_target) << "step " << t + 1;
    EXPECT_EQ(trace.used[t + 2].target_cube_pos, new_target) << "step " << t + 2;
  }
  EXPECT_GE(switches, 2);
}

TEST(ManipCollector, NoisyNoiseStdIsXiTimesOneOneOneThreeTen) {
  // The stored action is clip(oracle + N(0, xi (1, 1, 1, 3, 10))). Per episode (one xi):
  //   position and yaw: where the oracle's command is small (|a| <= 0.3) the clip rarely bites,
  //     so the residual's rms is xi and 3 xi;
  //   gripper: the oracle commands exactly -1 or +1, so the stored value leaves the bound only
  //     when the noise points inward: the mean inward distance is 10 xi sqrt(2 / pi) = 7.98 xi.
  // Two episodes of 1001 steps without random actions; ratios to the position rms within 20 %
  // (each rests on hundreds of samples).
  struct Sums {
    double pos2 = 0, yaw2 = 0, grip = 0;
    int pos_n = 0, yaw_n = 0, grip_n = 0;
  } sums[2];
  ManipCollectOptions o;
  o.kind = ManipDataKind::kNoisy;
  o.episodes = 2;
  o.seed = 21;
  o.threads = 1;
  o.p_random = 0;
  std::vector<std::array<double, 5>> oracle;
  o.trace = [&](const ManipTraceStep& s) {
    ASSERT_NE(s.oracle_action, nullptr);
    oracle.push_back({s.oracle_action[0], s.oracle_action[1], s.oracle_action[2],
                      s.oracle_action[3], s.oracle_action[4]});
  };
  const ManipData data = Collect(Layout("cube-single"), o);
  ASSERT_EQ(oracle.size(), 2002u);
  for (std::size_t r = 0; r < oracle.size(); ++r) {
    Sums& e = sums[r / 1001];
    const float* a = &data.raw.actions[r * 5];
    for (int k = 0; k < 3; ++k) {
      if (std::abs(oracle[r][k]) > 0.3) continue;
      e.pos2 += (a[k] - oracle[r][k]) * (a[k] - oracle[r][k]);
      ++e.pos_n;
    }
    if (std::abs(oracle[r][3]) <= 0.3) {
      e.yaw2 += (a[3] - oracle[r][3]) * (a[3] - oracle[r][3]);
      ++e.yaw_n;
    }
    ASSERT_EQ(std::abs(oracle[r][4]), 1.0);
    if (std::abs(a[4]) < 1) {
      e.grip += std::abs(a[4] - oracle[r][4]);
      ++e.grip_n;
    }
  }
  for (const Sums& e : sums) {
    ASSERT_GT(e.pos_n, 200);
    ASSERT_GT(e.yaw_n, 100);
    ASSERT_GT(e.grip_n, 100);
    const double xi = std::sqrt(e.pos2 / e.pos_n);
    std::printf("noisy episode: xi ~ %.4f, yaw rms / xi %.2f, gripper inward mean / xi %.2f\n", xi,
                std::sqrt(e.yaw2 / e.yaw_n) / xi, e.grip / e.grip_n / xi);
    EXPECT_LE(xi, 0.1 * 1.2);
    if (xi < 0.01) continue;  // xi near 0: the ratios are noise on noise
    EXPECT_NEAR(std::sqrt(e.yaw2 / e.yaw_n) / xi, 3.0, 0.6);
    EXPECT_NEAR(e.grip / e.grip_n / xi, 10 * std::sqrt(2 / M_PI), 1.6);
  }
}

}  // namespace
}  // namespace dfc::actor
