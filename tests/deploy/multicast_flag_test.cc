// The multicast option (common/dds/config.h WithMulticast, deploy/cli/dds_flags.h --dds-multicast):
// the fragment that turns Cyclone's multicast on comes after the user's config (later settings
// win), the refusal without a config names the fix, the flag parses, and `dfc launch` hands it to
// every child it starts. What multicast does on a wire: tests/integration/fanout_multicast_test.cc.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <string>
#include <vector>

#include "common/dds/config.h"
#include "deploy/cli/dds_flags.h"
#include "deploy/cli/launch_plan.h"
#include "learner/config.h"

namespace dfc::deploy {
namespace {

constexpr const char* kFragment = ",<General><AllowMulticast>true</AllowMulticast></General>";

bool Has(const std::vector<std::string>& args, const std::string& a) {
  return std::find(args.begin(), args.end(), a) != args.end();
}

TEST(MulticastFlagTest, WithMulticastTurnsItOnAfterTheUsersConfig) {
  const StatusOr<std::string> c = dds::WithMulticast("file:///etc/dfc/cyclonedds-cluster.xml");
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(*c, std::string("file:///etc/dfc/cyclonedds-cluster.xml") + kFragment);
}

TEST(MulticastFlagTest, WithoutAConfigItIsRefusedUnlessCycloneddsUriNamesOne) {
  const char* saved = getenv("CYCLONEDDS_URI");
  const std::string keep = saved != nullptr ? saved : "";
  unsetenv("CYCLONEDDS_URI");
  const StatusOr<std::string> none = dds::WithMulticast("");
  EXPECT_FALSE(none.ok());
  EXPECT_NE(none.status().message().find("--dds-config"), std::string::npos)
      << none.status().message();
  setenv("CYCLONEDDS_URI", "file:///c.xml", 1);
  const StatusOr<std::string> env = dds::WithMulticast("");
  ASSERT_TRUE(env.ok()) << env.status().message();
  EXPECT_EQ(*env, std::string("file:///c.xml") + kFragment);
  if (saved != nullptr) {
    setenv("CYCLONEDDS_URI", keep.c_str(), 1);
  } else {
    unsetenv("CYCLONEDDS_URI");
  }
}

TEST(MulticastFlagTest, TheFlagParsesAndTravelsToTheLaunchersChildren) {
  CLI::App app;
  DdsFlags flags;
  AddDdsFlags(app, flags);
  std::vector<std::string> argv = {"--dds-config", "file:///c.xml", "--dds-multicast"};
  std::reverse(argv.begin(), argv.end());  // CLI11 takes the arguments last first
  app.parse(argv);
  EXPECT_TRUE(flags.multicast);
  EXPECT_TRUE(Has(DdsArgs(flags), "--dds-multicast"));
  flags.multicast = false;
  EXPECT_FALSE(Has(DdsArgs(flags), "--dds-multicast"));

  LaunchFlags f;
  f.actors = 2;
  f.dds = {.domain = 3, .tag = "mc", .config = "file:///c.xml", .multicast = true};
  learner::RunConfig cfg = learner::DefaultRunConfig();
  cfg.set_env("pointmaze-tworoute-v0");
  const auto specs = LaunchChildSpecs(f, cfg, DeriveLaunch(f, cfg), {.out = "/r", .dataset = "/d"});
  ASSERT_FALSE(specs.empty());
  for (const ChildSpec& s : specs) EXPECT_TRUE(Has(s.args, "--dds-multicast")) << s.name;
}

}  // namespace
}  // namespace dfc::deploy
