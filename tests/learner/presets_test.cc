// Tests learner/presets.{h,cc}: table values against the paper's and FQL's tables (docs/presets.md,
// "Task presets"), composition, the task/scale separation, and that every preset validates.
#include "learner/presets.h"

#include <gmock/gmock.h>
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

#include "learner/config.h"
#include "learner/o2o.h"

namespace dfc::learner {
namespace {

using ::google::protobuf::util::MessageDifferencer;
using ::testing::HasSubstr;

// The presets applied in order to the defaults with `agent` (fql by default: the tables' q_agg is
// FQL's, and only fql keeps a min).
RunConfig WithPresets(const std::vector<std::string>& names, const std::string& agent = "fql") {
  RunConfig cfg = DefaultRunConfig();
  cfg.mutable_agent()->set_agent(agent);
  for (const std::string& name : names) {
    const Status s = ApplyPreset(&cfg, name);
    EXPECT_TRUE(s.ok()) << name << ": " << s.message();
  }
  return cfg;
}

// The fields a task preset owns, and those a scale preset owns (presets.h).
struct TaskFields {
  double alpha, discount;
  std::string q_agg;
  std::int64_t steps, o2o_offline_steps, online_steps;
  double o2o_alpha;
  bool operator==(const TaskFields&) const = default;
};
TaskFields TaskPart(const RunConfig& c) {
  return {c.agent().alpha(),     c.agent().discount(), c.agent().q_agg(), c.steps(),
          c.o2o_offline_steps(), c.online_steps(),     c.o2o_alpha()};
}
struct ScaleFields {
  std::vector<int> hidden;
  int m, k, batch;
  bool operator==(const ScaleFields&) const = default;
};
ScaleFields ScalePart(const RunConfig& c) {
  return {HiddenDims(c.agent()), c.agent().num_return_samples(), c.agent().flow_steps(),
          c.agent().batch_size()};
}

TEST(Presets, OgbenchRows) {
  const RunConfig large = WithPresets({"ogbench/antmaze-large-navigate"});
  EXPECT_DOUBLE_EQ(large.agent().alpha(), 10);
  EXPECT_EQ(large.agent().q_agg(), "min");
  EXPECT_DOUBLE_EQ(large.agent().discount(), 0.99);
  EXPECT_EQ(large.steps(), 1000000);

  const RunConfig giant = WithPresets({"ogbench/antmaze-giant-navigate"});
  EXPECT_DOUBLE_EQ(giant.agent().alpha(), 10);
  EXPECT_DOUBLE_EQ(giant.agent().discount(), 0.995);
  EXPECT_EQ(giant.agent().q_agg(), "min");

  const RunConfig humanoid = WithPresets({"ogbench/humanoidmaze-medium-navigate"});
  EXPECT_DOUBLE_EQ(humanoid.agent().alpha(), 30);
  EXPECT_DOUBLE_EQ(humanoid.agent().discount(), 0.995);
  EXPECT_EQ(humanoid.agent().q_agg(), "mean");

  const RunConfig soccer = WithPresets({"ogbench/antsoccer-arena-navigate"});
  EXPECT_DOUBLE_EQ(soccer.agent().alpha(), 10);
  EXPECT_DOUBLE_EQ(soccer.agent().discount(), 0.995);

  for (const char* env : {"cube-single-play", "cube-double-play", "scene-play"}) {
    const RunConfig c = WithPresets({std::string("ogbench/") + env});
    EXPECT_DOUBLE_EQ(c.agent().alpha(), 300) << env;
    EXPECT_DOUBLE_EQ(c.agent().discount(), 0.99) << env;
  }
  for (const char* env : {"puzzle-3x3-play", "puzzle-4x4-play"}) {
    EXPECT_DOUBLE_EQ(WithPresets({std::string("ogbench/") + env}).agent().alpha(), 1000) << env;
  }
}

// The manipulation rows against the DFC paper's table (alpha), its common table (discount 0.99:
// manipulation is not among the 0.995 tasks, 1M steps) and FQL's README (q_agg mean: min only for
// antmaze-large / giant and adroit; no O2O alpha of its own, so the offline one).
TEST(Presets, ManipulationRowsAsThePaperAndFqlGiveThem) {
  const std::pair<const char*, double> rows[] = {{"ogbench/cube-single-play", 300},
                                                 {"ogbench/cube-double-play", 300},
                                                 {"ogbench/scene-play", 300},
                                                 {"ogbench/puzzle-3x3-play", 1000},
                                                 {"ogbench/puzzle-4x4-play", 1000}};
  for (const auto& [name, alpha] : rows) {
    const RunConfig c = WithPresets({name});
    EXPECT_DOUBLE_EQ(c.agent().alpha(), alpha) << name;
    EXPECT_DOUBLE_EQ(c.agent().discount(), 0.99) << name;
    EXPECT_EQ(c.agent().q_agg(), "mean") << name;
    EXPECT_EQ(c.steps(), 1000000) << name;
    EXPECT_DOUBLE_EQ(c.o2o_alpha(), 0) << name;  // the offline alpha online too
    EXPECT_DOUBLE_EQ(O2oRunConfig(c).agent().alpha(), alpha) << name;
    EXPECT_EQ(c.o2o_offline_steps(), 1000000) << name;
    EXPECT_EQ(c.online_steps(), 1000000) << name;
  }
}

TEST(Presets, PointmazeUsesAntmazeNavigateValuesAndSaysSo) {
  for (const char* size : {"medium", "large", "giant", "teleport"}) {
    const std::string name = std::string("ogbench/pointmaze-") + size + "-navigate";
    const RunConfig c = WithPresets({name});
    EXPECT_DOUBLE_EQ(c.agent().alpha(), 10) << name;
    EXPECT_DOUBLE_EQ(c.agent().discount(), 0.99) << name;
    EXPECT_THAT(DescribePreset(name), HasSubstr("Not in the paper's table"));
    EXPECT_THAT(DescribePreset(name), HasSubstr("antmaze-navigate"));
  }
}

TEST(Presets, D4rlRows) {
  const RunConfig large_play = WithPresets({"d4rl/antmaze-large-play-v2"});
  EXPECT_DOUBLE_EQ(large_play.agent().alpha(), 3);
  EXPECT_EQ(large_play.steps(), 500000);
  EXPECT_EQ(large_play.agent().q_agg(), "mean");
  EXPECT_DOUBLE_EQ(WithPresets({"d4rl/antmaze-umaze-v2"}).agent().alpha(), 10);
  EXPECT_DOUBLE_EQ(WithPresets({"d4rl/antmaze-large-diverse-v2"}).agent().alpha(), 3);

  const RunConfig pen = WithPresets({"d4rl/pen-cloned-v1"});
  EXPECT_DOUBLE_EQ(pen.agent().alpha(), 10000);
  EXPECT_EQ(pen.agent().q_agg(), "min");
  EXPECT_EQ(pen.steps(), 500000);
  EXPECT_DOUBLE_EQ(WithPresets({"d4rl/pen-expert-v1"}).agent().alpha(), 3000);
  EXPECT_DOUBLE_EQ(WithPresets({"d4rl/door-human-v1"}).agent().alpha(), 30000);
  EXPECT_DOUBLE_EQ(WithPresets({"d4rl/hammer-cloned-v1"}).agent().alpha(), 10000);
  EXPECT_DOUBLE_EQ(WithPresets({"d4rl/relocate-human-v1"}).agent().alpha(), 10000);

  // Every adroit row uses clipped double Q; no D4RL antmaze row does.
  for (const std::string& name : PresetNames()) {
    if (name.rfind("d4rl/", 0) != 0) continue;
    const bool antmaze = name.rfind("d4rl/antmaze-", 0) == 0;
    EXPECT_EQ(WithPresets({name}).agent().q_agg(), antmaze ? "mean" : "min") << name;
    EXPECT_EQ(WithPresets({name}).steps(), 500000) << name;
  }
}

// FQL's O2O runs: one alpha for both phases, its README's value where it gives one (o2o_alpha),
// else 0 = the offline alpha; 1M offline steps (D4RL too, not its offline 500K) and 1M online.
TEST(Presets, OfflineToOnlineAlphaAndStepsAsFqlRunsThem) {
  const auto o2o_alpha = [](const std::string& name) {
    return O2oRunConfig(WithPresets({name})).agent().alpha();
  };
  EXPECT_DOUBLE_EQ(o2o_alpha("d4rl/pen-cloned-v1"), 1000);
  EXPECT_DOUBLE_EQ(o2o_alpha("d4rl/door-cloned-v1"), 1000);
  EXPECT_DOUBLE_EQ(o2o_alpha("d4rl/hammer-cloned-v1"), 1000);
  EXPECT_DOUBLE_EQ(o2o_alpha("d4rl/relocate-cloned-v1"), 10000);
  EXPECT_DOUBLE_EQ(o2o_alpha("ogbench/humanoidmaze-medium-navigate"), 100);
  EXPECT_DOUBLE_EQ(o2o_alpha("ogbench/antsoccer-arena-navigate"), 30);
  // No published O2O value: the offline alpha, and o2o_alpha 0 says so.
  EXPECT_DOUBLE_EQ(o2o_alpha("ogbench/cube-double-play"), 300);
  EXPECT_DOUBLE_EQ(o2o_alpha("d4rl/antmaze-large-play-v2"), 3);
  EXPECT_DOUBLE_EQ(o2o_alpha("d4rl/pen-human-v1"), 10000);
  EXPECT_DOUBLE_EQ(WithPresets({"d4rl/pen-human-v1"}).o2o_alpha(), 0);
  // The offline run keeps the offline alpha.
  EXPECT_DOUBLE_EQ(WithPresets({"ogbench/humanoidmaze-medium-navigate"}).agent().alpha(), 30);
  for (const std::string& name : PresetNames()) {
    if (FindTaskPreset(name) == nullptr) continue;
    const RunConfig c = WithPresets({name});
    EXPECT_EQ(c.o2o_offline_steps(), 1000000) << name;
    EXPECT_EQ(c.online_steps(), 1000000) << name;
  }
  EXPECT_EQ(WithPresets({"d4rl/pen-cloned-v1"}).steps(), 500000);  // offline D4RL
  EXPECT_THAT(DescribePreset("d4rl/pen-cloned-v1"),
              HasSubstr("1000000 offline + 1000000 online steps, alpha 1000 in both phases"));
}

// q_agg is FQL's ensemble aggregation: a preset gives the single-critic agents mean, FQL its min.
TEST(Presets, QaggMinOnlyForFqlTheOthersGetMean) {
  for (const char* name : {"ogbench/antmaze-large-navigate", "d4rl/pen-cloned-v1"}) {
    EXPECT_EQ(WithPresets({name}, "fql").agent().q_agg(), "min") << name;
    for (const char* agent : {"dfc", "fc", "dc"}) {
      const RunConfig c = WithPresets({name}, agent);
      EXPECT_EQ(c.agent().q_agg(), "mean") << name << " " << agent;
      EXPECT_TRUE(Validate(c).ok()) << name << " " << agent;
    }
  }
  EXPECT_THAT(DescribePreset("ogbench/antmaze-large-navigate"), HasSubstr("get mean"));
}

TEST(Presets, PaperScaleEqualsTheDefaults) {
  const RunConfig paper = WithPresets({"paper"}, DefaultRunConfig().agent().agent());
  EXPECT_EQ(ScalePart(paper), ScalePart(DefaultRunConfig()));
  EXPECT_EQ(ScalePart(paper), (ScaleFields{{512, 512, 512, 512}, 51, 10, 256}));
  RunConfig expected = DefaultRunConfig();
  expected.set_preset("paper");
  EXPECT_TRUE(MessageDifferencer::Equals(paper, expected));
}

TEST(Presets, CpuSmallScale) {
  EXPECT_EQ(ScalePart(WithPresets({"cpu-small"})), (ScaleFields{{256, 256}, 16, 5, 256}));
  EXPECT_THAT(DescribePreset("cpu-small"), HasSubstr("M * K * width^2"));
}

TEST(Presets, ComposeInOrderAndRecordProvenance) {
  const RunConfig both = WithPresets({"ogbench/antmaze-large-navigate", "cpu-small"});
  EXPECT_EQ(TaskPart(both), TaskPart(WithPresets({"ogbench/antmaze-large-navigate"})));
  EXPECT_EQ(ScalePart(both), ScalePart(WithPresets({"cpu-small"})));
  EXPECT_EQ(both.preset(), "ogbench/antmaze-large-navigate,cpu-small");

  // Kinds commute; within a kind the later preset wins.
  const RunConfig swapped = WithPresets({"cpu-small", "ogbench/antmaze-large-navigate"});
  EXPECT_EQ(TaskPart(swapped), TaskPart(both));
  EXPECT_EQ(ScalePart(swapped), ScalePart(both));
  const RunConfig two_tasks =
      WithPresets({"ogbench/antmaze-giant-navigate", "ogbench/puzzle-3x3-play"});
  EXPECT_EQ(TaskPart(two_tasks), TaskPart(WithPresets({"ogbench/puzzle-3x3-play"})));
  EXPECT_EQ(ScalePart(WithPresets({"cpu-small", "paper"})), ScalePart(DefaultRunConfig()));
}

TEST(Presets, ScalesNeverTouchTaskFieldsAndTasksNeverTouchWidths) {
  RunConfig base = DefaultRunConfig();
  ASSERT_TRUE(ApplyOverride(&base, "alpha=123").ok());
  ASSERT_TRUE(ApplyOverride(&base, "discount=0.9").ok());
  ASSERT_TRUE(ApplyOverride(&base, "hidden_dims=7,7,7").ok());
  ASSERT_TRUE(ApplyOverride(&base, "num_return_samples=3").ok());
  for (const std::string& name : PresetNames()) {
    RunConfig c = base;
    ASSERT_TRUE(ApplyPreset(&c, name).ok()) << name;
    if (FindScalePreset(name) != nullptr) {
      EXPECT_EQ(TaskPart(c), TaskPart(base)) << name;
    } else {
      ASSERT_NE(FindTaskPreset(name), nullptr) << name;
      EXPECT_EQ(ScalePart(c), ScalePart(base)) << name;
    }
    // Neither kind touches anything outside its fields (other than the provenance record).
    RunConfig c_rest = c, base_rest = base;
    for (RunConfig* r : {&c_rest, &base_rest}) {
      r->clear_preset();
      r->mutable_agent()->clear_alpha();
      r->mutable_agent()->clear_discount();
      r->mutable_agent()->clear_q_agg();
      r->clear_steps();
      r->clear_o2o_offline_steps();
      r->clear_online_steps();
      r->clear_o2o_alpha();
      r->mutable_agent()->clear_hidden_dims();
      r->mutable_agent()->clear_num_return_samples();
      r->mutable_agent()->clear_flow_steps();
      r->mutable_agent()->clear_batch_size();
    }
    EXPECT_TRUE(MessageDifferencer::Equals(c_rest, base_rest)) << name;
  }
}

TEST(Presets, EveryNameAppliesValidatesAndIsDescribed) {
  const std::vector<std::string> names = PresetNames();
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), names.size());
  // 10 OGBench environments of the paper + 4 pointmaze, 6 D4RL antmaze + 12 adroit, 2 scales.
  EXPECT_EQ(names.size(), 10u + 4u + 6u + 12u + 2u);
  for (const std::string& name : names) {
    RunConfig cfg = DefaultRunConfig();
    ASSERT_TRUE(ApplyPreset(&cfg, name).ok()) << name;
    const Status valid = Validate(cfg);
    EXPECT_TRUE(valid.ok()) << name << ": " << valid.message();
    EXPECT_EQ(cfg.preset(), name);
    EXPECT_THAT(DescribePreset(name), HasSubstr(name + ": ")) << name;
    EXPECT_TRUE((FindTaskPreset(name) != nullptr) != (FindScalePreset(name) != nullptr)) << name;
    if (FindTaskPreset(name) != nullptr) {
      EXPECT_TRUE(name.rfind("ogbench/", 0) == 0 || name.rfind("d4rl/", 0) == 0) << name;
    }
    // Applied on top of the other scale, too.
    ASSERT_TRUE(ApplyPreset(&cfg, "cpu-small").ok());
    EXPECT_TRUE(Validate(cfg).ok()) << name << " + cpu-small";
  }
}

TEST(Presets, UnknownNameListsKnownOnesAndLeavesConfigAlone) {
  RunConfig cfg = DefaultRunConfig();
  const Status s = ApplyPreset(&cfg, "ogbench/antmaze-huge-navigate");
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("unknown preset \"ogbench/antmaze-huge-navigate\""));
  EXPECT_THAT(s.message(), HasSubstr("ogbench/antmaze-large-navigate"));
  EXPECT_THAT(s.message(), HasSubstr("cpu-small"));
  EXPECT_TRUE(MessageDifferencer::Equals(cfg, DefaultRunConfig()));
  EXPECT_EQ(DescribePreset("nope"), "");
}

}  // namespace
}  // namespace dfc::learner
