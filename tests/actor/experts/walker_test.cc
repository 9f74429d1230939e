// The shipped walker (actor/experts/weights/ant-xy-walker.dfcpol, trained by dfc's SAC on
// ant-xy-v0; docs/results.md): it loads as a walker, and at its mode it walks the ant at least
// 1 m along each of 8 commanded directions within 100 steps (10 s), from several reset seeds.
// A policy file that is not a walker is refused with what it is.
#include "actor/experts/walker.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "actor/envs/ant_xy_env.h"
#include "actor/envs/registry.h"
#include "common/rng.h"
#include "tests/support/temp_dir.h"

namespace dfc::actor {
namespace {

TEST(WalkerTest, WalksAtLeastOneMetreTowardEachOfEightDirectionsIn100Steps) {
  auto walker = LoadWalker();
  ASSERT_TRUE(walker.ok()) << walker.status().message();
  EXPECT_EQ(walker->env, "ant-xy-v0");
  auto policy = MakePolicy(*walker);
  ASSERT_TRUE(policy.ok()) << policy.status().message();
  (*policy)->set_deterministic(true);
  auto model = OpenFloorAntModel();
  ASSERT_TRUE(model.ok());
  AntXyEnv env(*model);
  std::vector<float> obs(29), action(8);
  Rng rng(0);
  double worst = 1e9;
  for (std::uint64_t seed = 0; seed < 3; ++seed) {
    for (int k = 0; k < 8; ++k) {
      const double angle = 2 * M_PI * k / 8;
      const double dx = std::cos(angle), dy = std::sin(angle);
      env.Reset(seed * 8 + k, obs.data());
      env.set_direction(dx, dy);
      obs[27] = static_cast<float>(dx);  // the commanded direction, as the observation carries it
      obs[28] = static_cast<float>(dy);
      const auto start = env.xy();
      bool fell = false;
      for (int t = 0; t < 100 && !fell; ++t) {
        (*policy)->Act(obs.data(), action.data(), rng);
        fell = env.Step(action.data(), obs.data()).terminated;  // unhealthy: torso z out of range
        EXPECT_FALSE(fell) << "seed " << seed << " direction " << k << " fell at step " << t;
        obs[27] = static_cast<float>(dx);  // hold the command past the env's 100-step resample
        obs[28] = static_cast<float>(dy);
      }
      const auto end = env.xy();
      const double along = (end[0] - start[0]) * dx + (end[1] - start[1]) * dy;
      EXPECT_GE(along, 1.0) << "seed " << seed << " direction " << k << " (" << dx << ", " << dy
                            << "): " << along << " m";
      worst = std::min(worst, along);
    }
  }
  std::printf("the walker's worst progress over 8 directions x 3 seeds: %.2f m in 100 steps\n",
              worst);
}

TEST(WalkerTest, APolicyFileThatIsNotAWalkerIsRefusedWithWhatItIs) {
  testing::ScopedTempDir dir;
  PolicyFile f;
  f.kind = PolicyKind::kOneStep;
  f.obs_dim = 2;
  f.action_dim = 2;
  f.hidden = {8};
  f.weights.assign(MakeLearnedPolicy(f.kind, 2, 2, f.hidden, false)->weight_count(), 0.0f);
  ASSERT_TRUE(WritePolicyFile(dir.File("p.dfcpol"), f).ok());
  auto w = LoadWalker(dir.File("p.dfcpol"));
  ASSERT_FALSE(w.ok());
  EXPECT_NE(w.status().message().find("one-step policy of 2 -> 2, not a walker"), std::string::npos)
      << w.status().message();
  auto missing = LoadWalker(dir.File("none.dfcpol"));
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("--walker FILE"), std::string::npos);
  // What the walker is for and how to get one, then the read error, which names the file.
  const std::string& why = missing.status().message();
  EXPECT_EQ(why.rfind("the ant's walker (train one with `dfc launch --config ", 0), 0u) << why;
  EXPECT_NE(why.find("--walker FILE): "), std::string::npos) << why;
  EXPECT_NE(why.find("none.dfcpol"), std::string::npos) << why;
}

}  // namespace
}  // namespace dfc::actor
