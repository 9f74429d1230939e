// Tests deploy/cli/launch_plan.{h,cc}: the child processes `dfc launch` starts, built without
// starting anything — which roles, in which order, with which arguments and restart policies.
#include "deploy/cli/launch_plan.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "learner/config.h"

namespace dfc::deploy {
namespace {

learner::RunConfig Config() {
  learner::RunConfig c = learner::DefaultRunConfig();
  c.set_env("pointmaze-tworoute-v0");
  c.set_seed(7);
  c.mutable_agent()->set_batch_size(64);
  return c;
}

// The value after `flag` in `args`, or "" when absent.
std::string After(const std::vector<std::string>& args, const std::string& flag) {
  auto it = std::find(args.begin(), args.end(), flag);
  return it == args.end() || it + 1 == args.end() ? "" : *(it + 1);
}

bool HasArg(const std::vector<std::string>& args, const std::string& a) {
  return std::find(args.begin(), args.end(), a) != args.end();
}

TEST(LaunchPlanTest, DefaultRolesStartReplayThenLearnerThenActorsWithTheirPolicies) {
  LaunchFlags f;
  f.actors = 2;
  f.dds = {.domain = 17, .tag = "run-a", .config = ""};
  const learner::RunConfig cfg = Config();
  const learner::O2oPlan plan = learner::PlanO2o(cfg, 300, 600);
  const auto specs =
      LaunchChildSpecs(f, cfg, plan, {.out = "/r", .dataset = "/d.npz", .actor_noise = 0.3});
  ASSERT_EQ(specs.size(), 4u);
  EXPECT_EQ(specs[0].name, "replay");
  EXPECT_EQ(specs[1].name, "learner");
  EXPECT_EQ(specs[2].name, "actor-0");
  EXPECT_EQ(specs[3].name, "actor-1");
  for (const ChildSpec& s : specs) {
    EXPECT_EQ(After(s.args, "--domain"), "17") << s.name;
    EXPECT_EQ(After(s.args, "--tag"), "run-a") << s.name;
  }
  // Replay: the dataset, the learner's batch size, its snapshot in the run; restarts resume it.
  const ChildSpec& replay = specs[0];
  EXPECT_EQ(replay.args[0], "replay");
  EXPECT_EQ(After(replay.args, "--dataset"), "/d.npz");
  EXPECT_EQ(After(replay.args, "--batch-size"), "64");
  EXPECT_EQ(After(replay.args, "--snapshot"), "/r/replay.dfcsnap");
  EXPECT_EQ(After(replay.args, "--min-size"), "1");
  // Room for every online transition beside the data (with the limiter's slack).
  EXPECT_GE(std::stoll(After(replay.args, "--online-rows")), 600);
  EXPECT_EQ(replay.max_restarts, 10);
  EXPECT_FALSE(replay.essential);
  EXPECT_TRUE(replay.restart_args.empty());
  // Learner: the plan's steps; essential; a restart resumes its run.
  const ChildSpec& learner = specs[1];
  EXPECT_EQ(After(learner.args, "--out"), "/r");
  EXPECT_EQ(After(learner.args, "--offline-steps"), "300");
  EXPECT_EQ(After(learner.args, "--online-steps"), "600");
  EXPECT_EQ(After(learner.args, "--actors-on-host"), "2");
  EXPECT_TRUE(HasArg(learner.args, "--replay-on-host"));
  EXPECT_FALSE(HasArg(learner.args, "--init-from"));
  EXPECT_TRUE(learner.essential);
  EXPECT_EQ(learner.max_restarts, 5);
  EXPECT_EQ(learner.restart_args, std::vector<std::string>{"--resume"});
  // Actors: their ids, the noise, distinct seeds; each told its incarnation.
  for (int i = 0; i < 2; ++i) {
    const ChildSpec& a = specs[2 + i];
    EXPECT_EQ(After(a.args, "--id"), std::to_string(i));
    EXPECT_EQ(std::stod(After(a.args, "--noise")), 0.3);
    EXPECT_EQ(After(a.args, "--seed"), std::to_string(7000 + i));
    EXPECT_TRUE(a.pass_incarnation);
    EXPECT_EQ(a.max_restarts, 20);
    EXPECT_FALSE(a.essential);
  }
}

TEST(LaunchPlanTest, SacWithoutADatasetStartsOnlineFromAnEmptyReplayAfterItsWarmup) {
  learner::RunConfig cfg = Config();
  cfg.set_env("ant-xy-v0");
  cfg.mutable_agent()->set_agent("sac");
  // sac without a dataset: 0 offline steps unless --offline-steps says otherwise.
  const learner::O2oPlan plan = learner::PlanO2o(cfg, -1, 5000);
  EXPECT_EQ(plan.offline_steps, 0);
  EXPECT_NE(plan.offline_from.find("online from scratch"), std::string::npos);
  EXPECT_TRUE(learner::FromScratch(cfg, plan));
  EXPECT_EQ(learner::OnlineWarmup(cfg, plan), learner::kFromScratchWarmup);
  EXPECT_EQ(learner::PlanO2o(cfg, 300, 5000).offline_steps, 300);
  LaunchFlags f;
  f.actors = 1;
  const auto specs = LaunchChildSpecs(
      f, cfg, plan,
      {.out = "/r", .dataset = "", .online_warmup = learner::OnlineWarmup(cfg, plan)});
  ASSERT_EQ(specs.size(), 3u);
  const ChildSpec& replay = specs[0];
  EXPECT_FALSE(HasArg(replay.args, "--dataset"));  // the env gives the dims
  EXPECT_EQ(After(replay.args, "--env"), "ant-xy-v0");
  EXPECT_EQ(After(replay.args, "--min-size"), "10000");
  EXPECT_EQ(After(specs[1].args, "--offline-steps"), "0");
  // The config's online_warmup wins; a run with offline data needs none by default.
  cfg.set_online_warmup(2500);
  EXPECT_EQ(learner::OnlineWarmup(cfg, plan), 2500);
  learner::RunConfig o2o = Config();
  o2o.set_dataset("/d.npz");
  EXPECT_FALSE(learner::FromScratch(o2o, learner::PlanO2o(o2o, 0, 10)));
  EXPECT_EQ(learner::OnlineWarmup(o2o, learner::PlanO2o(o2o, 0, 10)), 1);
  EXPECT_EQ(learner::PlanO2o(o2o, -1, 10).offline_steps, o2o.o2o_offline_steps());
}

TEST(LaunchPlanTest, AnActorsOnlyHostStartsItsActorIdsAndNothingElse) {
  LaunchFlags f;
  f.roles = "actors";
  f.actors = 3;
  f.actor_id_base = 10;
  const learner::RunConfig cfg = Config();
  const auto specs = LaunchChildSpecs(f, cfg, learner::PlanO2o(cfg, 1, 1), {.out = "/r"});
  ASSERT_EQ(specs.size(), 3u);
  EXPECT_EQ(specs[0].name, "actor-10");
  EXPECT_EQ(specs[2].name, "actor-12");
  EXPECT_EQ(After(specs[2].args, "--id"), "12");
}

TEST(LaunchPlanTest, TheLearnerGetsTheUsersConfigFlagsWithThreadsLast) {
  LaunchFlags f;
  f.roles = "learner";
  f.init_from = "/prev";
  f.learner_threads = 3;
  f.config.agent = "fql";
  f.config.presets = {"cpu-small"};
  f.config.sets = {"threads=1", "log_every=5"};
  const learner::RunConfig cfg = Config();
  const auto specs = LaunchChildSpecs(f, cfg, learner::PlanO2o(cfg, 1, 1), {.out = "/r"});
  ASSERT_EQ(specs.size(), 1u);
  const std::vector<std::string>& args = specs[0].args;
  EXPECT_EQ(After(args, "--init-from"), "/prev");
  EXPECT_EQ(After(args, "--agent"), "fql");
  EXPECT_EQ(After(args, "--preset"), "cpu-small");
  EXPECT_EQ(After(args, "--env"), "pointmaze-tworoute-v0");
  EXPECT_EQ(After(args, "--actors-on-host"), "0");
  EXPECT_FALSE(HasArg(args, "--replay-on-host"));
  // The last --set is the launcher's threads, so it wins over the user's threads=1.
  auto last_set = std::find(args.rbegin(), args.rend(), "--set");
  ASSERT_NE(last_set, args.rend());
  EXPECT_EQ(*(last_set - 1), "threads=3");
}

TEST(LaunchPlanTest, HasRoleMatchesWholeNames) {
  EXPECT_TRUE(HasRole("replay,learner,actors", "learner"));
  EXPECT_FALSE(HasRole("replay,actors", "learner"));
  EXPECT_FALSE(HasRole("actorsx", "actors"));
}

}  // namespace
}  // namespace dfc::deploy
