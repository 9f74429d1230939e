// Tests deploy/cli/launch_plan.{h,cc}: the child processes `dfc launch` starts, built without
// starting anything — which roles, in which order, with which arguments and restart policies.
#include "deploy/cli/launch_plan.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "common/check.h"
#include "common/dds/config.h"
#include "deploy/cli/config_flags.h"
#include "learner/agent_options.h"
#include "learner/config.h"
#include "learner/o2o.h"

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
  f.offline_steps = 300;
  f.online_steps = 600;
  const learner::RunConfig cfg = Config();
  const auto specs =
      LaunchChildSpecs(f, cfg, DeriveLaunch(f, cfg), {.out = "/r", .dataset = "/d.npz"});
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
  EXPECT_EQ(After(replay.args, "--wal"), "/r/replay.wal");  // its write-ahead log beside it
  EXPECT_EQ(After(replay.args, "--min-size"), "1");
  // Room for every online transition beside the data (with the limiter's slack).
  EXPECT_GE(std::stoll(After(replay.args, "--online-rows")), 600);
  EXPECT_EQ(replay.max_restarts, 10);
  // Kills of the replay lose nothing: a few in a row must not make the launcher give it up.
  EXPECT_EQ(replay.max_same_failures, 0);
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
  // Actors: their ids, distinct seeds; each told its incarnation. No noise: they act with the
  // one the learner publishes (LaunchDerivationTest).
  for (int i = 0; i < 2; ++i) {
    const ChildSpec& a = specs[2 + i];
    EXPECT_EQ(After(a.args, "--id"), std::to_string(i));
    EXPECT_FALSE(HasArg(a.args, "--noise"));
    EXPECT_EQ(After(a.args, "--seed"), std::to_string(7000 + i));
    EXPECT_TRUE(a.pass_incarnation);
    EXPECT_EQ(a.max_restarts, 20);
    EXPECT_FALSE(a.essential);
  }
}

// --no-wal: the replay keeps its snapshot but runs without the log.
TEST(LaunchPlanTest, NoWalStartsTheReplayWithoutItsLog) {
  LaunchFlags f;
  f.no_wal = true;
  const learner::RunConfig cfg = Config();
  const auto specs =
      LaunchChildSpecs(f, cfg, DeriveLaunch(f, cfg), {.out = "/r", .dataset = "/d.npz"});
  ASSERT_FALSE(specs.empty());
  ASSERT_EQ(specs[0].name, "replay");
  EXPECT_FALSE(HasArg(specs[0].args, "--wal"));
  EXPECT_EQ(After(specs[0].args, "--snapshot"), "/r/replay.dfcsnap");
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
  f.online_steps = 5000;
  const LaunchDerivation derived = DeriveLaunch(f, cfg);
  EXPECT_TRUE(derived.from_scratch);
  EXPECT_EQ(derived.online_warmup, learner::kFromScratchWarmup);
  const auto specs = LaunchChildSpecs(f, cfg, derived, {.out = "/r", .dataset = ""});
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
  const auto specs = LaunchChildSpecs(f, cfg, DeriveLaunch(f, cfg), {.out = "/r"});
  ASSERT_EQ(specs.size(), 3u);
  EXPECT_EQ(specs[0].name, "actor-10");
  EXPECT_EQ(specs[2].name, "actor-12");
  EXPECT_EQ(After(specs[2].args, "--id"), "12");
  // Each actor records what it sent in its own file of the run (incarnations appended).
  EXPECT_EQ(After(specs[0].args, "--sent-log"), "/r/actors/actor-10.sent");
  EXPECT_EQ(After(specs[2].args, "--sent-log"), "/r/actors/actor-12.sent");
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
  const auto specs = LaunchChildSpecs(f, cfg, DeriveLaunch(f, cfg), {.out = "/r"});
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

// The config `dfc learner` trains with, derived from the arguments launch gives its learner child
// the way RunLearner derives it: the config flags (BuildRunConfig), the step flags (PlanO2o),
// then LearnerRunConfig.
learner::RunConfig LearnerChildConfig(const ChildSpec& learner) {
  EXPECT_EQ(learner.args.at(0), "learner");
  CLI::App app;
  ConfigFlags flags;
  AddConfigFlags(app, flags);
  app.allow_extras();  // the learner's other flags (--out, --domain, ...)
  std::vector<std::string> reversed(learner.args.rbegin(), learner.args.rend() - 1);
  app.parse(reversed);  // CLI11 takes the arguments last first
  auto cfg = BuildRunConfig(flags);
  DFC_CHECK(cfg.ok()) << cfg.status().message();
  const learner::O2oPlan plan =
      learner::PlanO2o(*cfg, std::stoll(After(learner.args, "--offline-steps")),
                       std::stoll(After(learner.args, "--online-steps")));
  return learner::LearnerRunConfig(*cfg, plan);
}

// How launch derives each child's noise and alpha from the agent, the presets and --noise
// (DeriveLaunch + LaunchChildSpecs, as launch_cmd.cc calls them): the learner child ends up with
// the agent's noise (0 for fql and sac, 0.3 for dfc, fc and dc) or --noise, and with the preset's
// O2O alpha (humanoidmaze-medium: 100, against 30 offline); the actors are told no noise, so
// they act with the one the learner publishes.
TEST(LaunchPlanTest, DerivesTheLearnersNoiseAndAlphaFromTheAgentPresetsAndNoiseFlag) {
  for (const std::string agent : {"fql", "dfc", "fc", "dc", "sac"}) {
    for (const bool preset : {false, true}) {
      for (const double noise : {-1.0, 0.1}) {
        SCOPED_TRACE(agent + (preset ? " with the humanoidmaze-medium preset" : "") + " --noise " +
                     std::to_string(noise));
        LaunchFlags f;
        f.actors = 2;
        f.offline_steps = 5;
        f.online_steps = 10;
        f.noise = noise;
        f.config.agent = agent;
        f.config.env = "pointmaze-tworoute-v0";
        if (preset) f.config.presets = {"ogbench/humanoidmaze-medium-navigate"};
        auto cfg = BuildRunConfig(f.config);
        ASSERT_TRUE(cfg.ok()) << cfg.status().message();
        const LaunchDerivation d = DeriveLaunch(f, *cfg);
        const auto specs = LaunchChildSpecs(f, *cfg, d, {.out = "/r", .dataset = "/d.npz"});
        ASSERT_EQ(specs.size(), 4u);
        ASSERT_EQ(specs[1].name, "learner");
        const learner::RunConfig child = LearnerChildConfig(specs[1]);

        const bool own_noise = agent == "fql" || agent == "sac";
        const double want_noise = noise >= 0 ? noise : (own_noise ? 0.0 : 0.3);
        EXPECT_DOUBLE_EQ(child.agent().exploration_noise(), want_noise);
        EXPECT_DOUBLE_EQ(learner::ExplorationNoise(child.agent()), want_noise);
        const std::string source = noise >= 0 ? "--noise" : "the default for " + agent;
        EXPECT_NE(d.noise_note.find("std " +
                                    std::string(noise >= 0  ? "0.1"
                                                : own_noise ? "0"
                                                            : "0.3") +
                                    " (" + source),
                  std::string::npos)
            << d.noise_note;
        // One alpha for both phases, the one launch announces; the preset's O2O value.
        EXPECT_DOUBLE_EQ(child.agent().alpha(), d.plan.alpha);
        if (preset && agent != "sac") {
          EXPECT_DOUBLE_EQ(child.agent().alpha(), 100);
          EXPECT_DOUBLE_EQ(cfg->agent().alpha(), 30);  // the offline value, not the O2O one
        } else if (!preset) {
          EXPECT_DOUBLE_EQ(child.agent().alpha(), cfg->agent().alpha());
        }
        // The replay's warmup is the one the learner records.
        EXPECT_EQ(child.online_warmup(), d.online_warmup);
        EXPECT_EQ(After(specs[0].args, "--min-size"), std::to_string(d.online_warmup));
        for (const ChildSpec* a : {&specs[2], &specs[3]}) {
          EXPECT_FALSE(HasArg(a->args, "--noise")) << a->name;
        }
      }
    }
  }
}

// --noise with the learner here wins over the user's own --set, because it is the last --set.
TEST(LaunchPlanTest, NoiseFlagWinsOverTheConfigsForTheLearner) {
  LaunchFlags f;
  f.actors = 1;
  f.noise = 0.05;
  f.config.agent = "dfc";
  f.config.env = "pointmaze-tworoute-v0";
  f.config.sets = {"agent.exploration_noise=0.7"};
  auto cfg = BuildRunConfig(f.config);
  ASSERT_TRUE(cfg.ok()) << cfg.status().message();
  const auto specs = LaunchChildSpecs(f, *cfg, DeriveLaunch(f, *cfg), {.out = "/r"});
  EXPECT_DOUBLE_EQ(LearnerChildConfig(specs[1]).agent().exploration_noise(), 0.05);
  f.noise = -1;  // without it, the user's --set stands
  EXPECT_DOUBLE_EQ(
      LearnerChildConfig(LaunchChildSpecs(f, *cfg, DeriveLaunch(f, *cfg), {.out = "/r"})[1])
          .agent()
          .exploration_noise(),
      0.7);
}

// An actors-only host does not know the remote learner's agent (no --agent here means the
// default, dfc, whose 0.3 an FQL run must not get): without --noise its actors are told none and
// act with the noise the learner's weights carry; with --noise, that value, exactly.
TEST(LaunchPlanTest, AnActorsOnlyHostTakesTheLearnersNoiseUnlessGivenOne) {
  LaunchFlags f;
  f.roles = "actors";
  f.actors = 2;
  f.config.env = "pointmaze-tworoute-v0";
  auto cfg = BuildRunConfig(f.config);
  ASSERT_TRUE(cfg.ok()) << cfg.status().message();
  LaunchDerivation d = DeriveLaunch(f, *cfg);
  EXPECT_LT(d.actor_noise, 0);
  EXPECT_LT(d.learner_noise, 0);
  EXPECT_NE(d.noise_note.find("the noise the learner's weights carry"), std::string::npos)
      << d.noise_note;
  for (const ChildSpec& a : LaunchChildSpecs(f, *cfg, d, {.out = "/r"})) {
    EXPECT_FALSE(HasArg(a.args, "--noise")) << a.name;
  }
  f.noise = 0.05;
  d = DeriveLaunch(f, *cfg);
  EXPECT_NE(d.noise_note.find("std 0.05 (--noise"), std::string::npos) << d.noise_note;
  const auto specs = LaunchChildSpecs(f, *cfg, d, {.out = "/r"});
  ASSERT_EQ(specs.size(), 2u);
  for (const ChildSpec& a : specs) EXPECT_EQ(After(a.args, "--noise"), "0.05") << a.name;
}

// Sizing: every child gets the same participant count, enough for every process of the launch on
// this host (replay, learner, 64 actors, the launcher, 2 spare = 69), never below the default.
TEST(LaunchPlanTest, EveryChildGetsAConfigSizedForThePlansParticipantsOnThisHost) {
  LaunchFlags f;
  f.actors = 64;
  const learner::RunConfig cfg = Config();
  EXPECT_EQ(CountHostParticipants(f).total(), 69);
  const auto specs = LaunchChildSpecs(f, cfg, DeriveLaunch(f, cfg), {.out = "/r"});
  ASSERT_EQ(specs.size(), 66u);
  for (const ChildSpec& c : specs) {
    EXPECT_EQ(After(c.args, "--dds-participants"), "69") << c.name;
  }
  // The launcher's own bus takes the same flags, so the built-in config offers indices 0..68.
  EXPECT_EQ(SizedDds(f).participants, 69);
  EXPECT_NE(dds::LocalConfigXml("t", SizedDds(f).participants)
                .find("<MaxAutoParticipantIndex>69</MaxAutoParticipantIndex>"),
            std::string::npos);

  // An actors-only host counts its actors, the launcher and the headroom: 16 + 1 + 2, below the
  // default 32, which stays.
  f.roles = "actors";
  f.actors = 16;
  EXPECT_EQ(CountHostParticipants(f).total(), 19);
  EXPECT_EQ(SizedDds(f).participants, dds::kDefaultMaxParticipants);
  f.actors = 117;
  EXPECT_EQ(SizedDds(f).participants, 120);
}

TEST(LaunchPlanTest, AUsersOwnConfigOrCountIsPassedAsGivenNotResized) {
  LaunchFlags f;
  f.actors = 64;
  f.dds.config = "file:///etc/cyclonedds.xml";
  const learner::RunConfig cfg = Config();
  for (const ChildSpec& c : LaunchChildSpecs(f, cfg, DeriveLaunch(f, cfg), {.out = "/r"})) {
    EXPECT_FALSE(HasArg(c.args, "--dds-participants")) << c.name;
    EXPECT_EQ(After(c.args, "--dds-config"), "file:///etc/cyclonedds.xml") << c.name;
  }
  f.dds.config.clear();
  f.dds.participants = 40;
  EXPECT_EQ(SizedDds(f).participants, 40);
}

// The per-host limit: 120 participant indices. With the replay and the learner here that is 115
// actors; an actors-only host takes 117. One more is refused, naming the limit and the fix.
TEST(LaunchPlanTest, APlanOverThePerHostParticipantLimitIsRefusedNamingTheFix) {
  LaunchFlags f;
  f.actors = 115;
  EXPECT_EQ(MaxActorsOnHost(f), 115);
  EXPECT_TRUE(CheckHostLimit(f).ok());
  f.actors = 116;
  const Status s = CheckHostLimit(f);
  ASSERT_FALSE(s.ok());
  for (const char* part : {"121 DDS participants", "at most 120", "at most 115 actors",
                           "--roles actors", "--actor-id-base", "docs/multi-host.md"}) {
    EXPECT_NE(s.message().find(part), std::string::npos) << part << " not in: " << s.message();
  }
  f.roles = "actors";
  f.actors = 117;
  EXPECT_TRUE(CheckHostLimit(f).ok());
  f.actors = 118;
  EXPECT_FALSE(CheckHostLimit(f).ok());
  // Roles not started here take no index here.
  f.roles = "replay,learner";
  f.actors = 1000;
  EXPECT_TRUE(CheckHostLimit(f).ok());
}

TEST(LaunchPlanTest, HasRoleMatchesWholeNames) {
  EXPECT_TRUE(HasRole("replay,learner,actors", "learner"));
  EXPECT_FALSE(HasRole("replay,actors", "learner"));
  EXPECT_FALSE(HasRole("actorsx", "actors"));
}

}  // namespace
}  // namespace dfc::deploy
