// The ant through the commands a user runs with an antmaze dataset: `dfc dataset info --env`
// accepts it, `dfc train` trains on it, `dfc eval` evaluates the checkpoint in the simulated ant
// maze (OGBench and D4RL semantics), and `dfc launch` fine-tunes it online with an actor process
// stepping the ant (ant-xy-v0, the walker's task, has no offline data: launch says so); OGBench's
// goal-conditioned names are refused by train, eval and launch, and taken by dataset generate.
// The first datasets are OGBench's layout from episodes of our ant under random actions; the
// offline-to-online smoke runs on data `dfc dataset generate` collects with the shipped walker.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "actor/envs/registry.h"
#include "common/rng.h"
#include "replay/datasets/hdf5_file.h"
#include "replay/datasets/npz_dataset.h"
#include "tests/integration/run_files.h"
#include "tests/support/run_dfc.h"
#include "tests/support/temp_dir.h"

namespace dfc {
namespace {

using testing::RunCommand;

// A singletask name: train, eval and launch refuse OGBench's goal-conditioned dataset names.
constexpr const char* kEnv = "antmaze-medium-navigate-singletask-task1-v0";

// `episodes` episodes of `steps` rows of the ant under uniform random actions.
std::string AntDataset(const std::string& path, int episodes, int steps) {
  auto env = actor::MakeEnv(kEnv);
  EXPECT_TRUE(env.ok()) << env.status().message();
  replay::OgbenchEpisodes raw;
  raw.obs_dim = 29;
  raw.action_dim = 8;
  raw.qpos_dim = 15;
  raw.qvel_dim = 14;
  std::vector<float> obs(29), next(29), action(8), qpos(15), qvel(14);
  Rng rng(5);
  for (int e = 0; e < episodes; ++e) {
    (*env)->Reset(static_cast<std::uint64_t>(e), obs.data());
    for (int t = 0; t < steps; ++t) {
      for (float& a : action) a = static_cast<float>(rng.Uniform(-1, 1));
      (*env)->GetQpos(qpos.data());
      (*env)->GetQvel(qvel.data());
      raw.observations.insert(raw.observations.end(), obs.begin(), obs.end());
      raw.actions.insert(raw.actions.end(), action.begin(), action.end());
      raw.qpos.insert(raw.qpos.end(), qpos.begin(), qpos.end());
      raw.qvel.insert(raw.qvel.end(), qvel.begin(), qvel.end());
      raw.terminals.push_back(t + 1 == steps ? 1 : 0);
      (*env)->Step(action.data(), next.data());
      obs = next;
    }
  }
  const Status s = replay::SaveOgbenchNpz(path, raw);
  EXPECT_TRUE(s.ok()) << s.message();
  return path;
}

TEST(AntCliTest, ADatasetIsCheckedTrainedOnAndItsCheckpointEvaluatedInTheAntMaze) {
  dfc::testing::ScopedTempDir dir;
  const std::string data = AntDataset(dir.File("ant.npz"), 4, 101);
  const auto info = RunCommand(DFC_BINARY, "dataset info " + data + " --env " + kEnv);
  ASSERT_EQ(info.exit_code, 0) << info.output << info.stdout_text;

  const std::string run = dir.File("run");
  const auto train = RunCommand(
      DFC_BINARY, std::string("train --env ") + kEnv + " --dataset " + data +
                      " --agent fql --set hidden_dims=32,32 --set batch_size=16 --set eval_every=0"
                      " --steps 20 --out " +
                      run);
  ASSERT_EQ(train.exit_code, 0) << train.output;

  // The run's own task (OGBench: reward -1 per step, 1000 steps), then D4RL's medium maze.
  const auto eval = RunCommand(DFC_BINARY, "eval --checkpoint " + run + " --episodes 2 --json");
  ASSERT_EQ(eval.exit_code, 0) << eval.output;
  const auto j = nlohmann::json::parse(eval.stdout_text);
  EXPECT_EQ(j.at("env"), kEnv);
  EXPECT_EQ(j.at("episodes"), 2);
  // A 20-step policy does not cross the medium maze: every episode runs to the limit.
  EXPECT_EQ(j.at("length_mean"), 1000.0);
  EXPECT_EQ(j.at("return_mean"), -1000.0);
  const auto d4rl = RunCommand(
      DFC_BINARY, "eval --checkpoint " + run + " --env antmaze-medium-play-v2 --episodes 1 --json");
  ASSERT_EQ(d4rl.exit_code, 0) << d4rl.output;
  EXPECT_EQ(nlohmann::json::parse(d4rl.stdout_text).at("return_mean"), 0.0);  // D4RL: 0 or 1
}

// OGBench's goal-conditioned names (no `singletask`) name data, not a task dfc's agents can be
// measured on: eval, train and launch refuse them with a usage error naming the five singletask
// variants, and `dataset generate` / `dataset info` still take them.
TEST(AntCliTest, GoalConditionedNamesAreRefusedForTrainingAndEvaluationNotForData) {
  dfc::testing::ScopedTempDir dir;
  const std::string data = AntDataset(dir.File("ant.npz"), 2, 31);
  auto names_the_variants = [](const std::string& output, const std::string& base) {
    for (int task = 1; task <= 5; ++task) {
      const std::string v = base + "-singletask-task" + std::to_string(task) + "-v0";
      EXPECT_NE(output.find(v), std::string::npos) << v << " in: " << output;
    }
  };
  const std::string run = dir.File("run");
  const auto train_gc = RunCommand(
      DFC_BINARY, "train --env antmaze-medium-navigate-v0 --dataset " + data +
                      " --agent fql --set hidden_dims=32,32 --set batch_size=16 --set eval_every=0"
                      " --steps 5 --out " +
                      dir.File("refused"));
  EXPECT_EQ(train_gc.exit_code, 2) << train_gc.output;
  names_the_variants(train_gc.output, "antmaze-medium-navigate");
  EXPECT_FALSE(std::filesystem::exists(dir.File("refused") + "/config.txt"));

  const auto train = RunCommand(
      DFC_BINARY, std::string("train --env ") + kEnv + " --dataset " + data +
                      " --agent fql --set hidden_dims=32,32 --set batch_size=16 --set eval_every=0"
                      " --steps 5 --out " +
                      run);
  ASSERT_EQ(train.exit_code, 0) << train.output;
  const auto eval_gc = RunCommand(
      DFC_BINARY, "eval --checkpoint " + run + " --env antmaze-large-stitch-v0 --episodes 1");
  EXPECT_EQ(eval_gc.exit_code, 2) << eval_gc.output;
  names_the_variants(eval_gc.output, "antmaze-large-stitch");

  // Bounded: were the name taken, this would be a whole default run (1M + 1M steps).
  const auto launch_gc =
      RunCommand(DFC_BINARY,
                 "launch --env pointmaze-medium-navigate-v0 --agent fql --actors 1 --out " +
                     dir.File("launch"),
                 "timeout -s INT 20");
  EXPECT_EQ(launch_gc.exit_code, 2) << launch_gc.output;
  names_the_variants(launch_gc.output, "pointmaze-medium-navigate");
  EXPECT_FALSE(std::filesystem::exists(dir.File("launch") + "/data"));  // refused before data
  // The roles a user starts by hand on other hosts refuse the name too, before joining a bus.
  const std::vector<std::string> roles = {
      "actor --domain 231 --env antmaze-large-navigate-v0",
      "learner --domain 231 --env antmaze-large-navigate-v0 --agent fql --out " +
          dir.File("learner")};
  for (const std::string& role : roles) {
    const auto role_gc = RunCommand(DFC_BINARY, role, "timeout -s INT 20");
    EXPECT_EQ(role_gc.exit_code, 2) << role << ": " << role_gc.output;
    names_the_variants(role_gc.output, "antmaze-large-navigate");
  }

  const std::string gen = dir.File("antmaze-medium-stitch-v0.npz");
  const auto generate =
      RunCommand(DFC_BINARY,
                 "dataset generate --env antmaze-medium-stitch-v0 --episodes 2 --episode-steps 11"
                 " --threads 1 --out " +
                     gen);
  ASSERT_EQ(generate.exit_code, 0) << generate.output;
  const auto info =
      RunCommand(DFC_BINARY, "dataset info " + gen + " --env antmaze-medium-stitch-v0 --json");
  ASSERT_EQ(info.exit_code, 0) << info.output;
  EXPECT_EQ(nlohmann::json::parse(info.stdout_text).at("transitions"), 2 * 10);
}

// D4RL names: the collector returns the arrays and `dfc dataset generate` writes them as D4RL's
// HDF5, each row's collection goal under infos/goal, readable by `dfc dataset info`.
TEST(AntCliTest, GenerateWritesD4rlHdf5WithTheGoalColumn) {
  testing::ScopedTempDir dir;
  const std::string out = dir.File("antmaze-umaze-v2.hdf5");
  const auto generate = RunCommand(
      DFC_BINARY,
      "dataset generate --env antmaze-umaze-v2 --episodes 2 --episode-steps 11 --threads 1 --out " +
          out);
  ASSERT_EQ(generate.exit_code, 0) << generate.output;
  auto file = replay::Hdf5File::OpenReadOnly(out);
  ASSERT_TRUE(file.ok()) << file.status().message();
  auto goal = file->ReadFloat("infos/goal");
  ASSERT_TRUE(goal.ok()) << goal.status().message();
  EXPECT_EQ(goal->shape, (std::vector<std::int64_t>{22, 2}));
  EXPECT_TRUE(file->HasDataset("metadata/algorithm"));
  auto timeouts = file->ReadFloat("timeouts");
  ASSERT_TRUE(timeouts.ok()) << timeouts.status().message();
  EXPECT_EQ(timeouts->values[10], 1.0f);  // each episode's last row
  const auto info =
      RunCommand(DFC_BINARY, "dataset info " + out + " --env antmaze-umaze-v2 --json");
  ASSERT_EQ(info.exit_code, 0) << info.output;
  EXPECT_EQ(nlohmann::json::parse(info.stdout_text).at("format"), "d4rl_hdf5");
}

TEST(AntCliTest, LaunchFineTunesOnlineWithAnActorSteppingTheAnt) {
  dfc::testing::ScopedTempDir dir;
  const std::string data = AntDataset(dir.File("ant.npz"), 4, 101);
  const std::string run = dir.File("run");
  const auto launch = RunCommand(
      DFC_BINARY,
      std::string("launch --env ") + kEnv + " --dataset " + data +
          " --agent fql --set hidden_dims=32,32 --set batch_size=16 --set eval_every=50"
          " --set eval_episodes=1 --actors 1 --offline-steps 50 --online-steps 100 --tag ant-cli-" +
          std::to_string(getpid()) + " --domain " + std::to_string(20 + getpid() % 200) +
          " --out " + run);
  ASSERT_EQ(launch.exit_code, 0) << launch.output;
  const auto eval = testing::ReadCsv(run + "/eval.csv");
  ASSERT_GE(eval.rows.size(), 2u) << testing::Slurp(run + "/eval.csv");
  EXPECT_EQ(eval.At(eval.rows.size() - 1, "step"), 150);
  EXPECT_EQ(eval.At(eval.rows.size() - 1, "online"), 1);
  const auto c = testing::ReplayCounters(run + "/logs/replay.log");
  ASSERT_FALSE(c.empty()) << testing::Slurp(run + "/logs/replay.log");
  EXPECT_EQ(c.at("rejected"), 0);
  EXPECT_GE(c.at("limiter_inserts"), 100 - 16 - 64);  // the ant's 29-float transitions arrived

  // ant-xy-v0 has no offline data: an offline-to-online launch there says what to do instead.
  const auto none = RunCommand(
      DFC_BINARY, "launch --env ant-xy-v0 --agent fql --actors 1 --out " + dir.File("no-data"));
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.output.find("has no offline data"), std::string::npos) << none.output;
}

// The offline-to-online smoke: FQL at cpu-small on antmaze-medium navigate data that
// `dfc dataset generate` collected with the shipped walker, fine-tuned through `dfc launch` with
// 2 actors on a singletask goal (the data relabelled on load), in bounded time.
TEST(AntCliTest, FqlFineTunesOnGeneratedAntmazeMediumDataWithTwoActors) {
  dfc::testing::ScopedTempDir dir;
  const std::string data = dir.File("antmaze-medium-navigate-v0.npz");
  const auto gen = RunCommand(DFC_BINARY,
                              "dataset generate --env antmaze-medium-navigate-v0 --episodes 6 "
                              "--episode-steps 201 --seed 3 --out " +
                                  data);
  ASSERT_EQ(gen.exit_code, 0) << gen.output;
  EXPECT_NE(gen.output.find("navigate data with the walker"), std::string::npos) << gen.output;
  const auto info = RunCommand(DFC_BINARY, "dataset info " + data + " --json");
  ASSERT_EQ(info.exit_code, 0) << info.output;
  EXPECT_EQ(nlohmann::json::parse(info.stdout_text).at("transitions"), 6 * 200);

  const std::string run = dir.File("run");
  const auto launch = RunCommand(
      DFC_BINARY, "launch --env antmaze-medium-navigate-singletask-task1-v0 --dataset " + data +
                      " --agent fql --preset cpu-small --set eval_every=100 --set eval_episodes=1"
                      " --actors 2 --offline-steps 100 --online-steps 100 --tag ant-o2o-" +
                      std::to_string(getpid()) + " --domain " +
                      std::to_string(20 + (getpid() + 7) % 200) + " --out " + run);
  ASSERT_EQ(launch.exit_code, 0) << launch.output;
  const auto eval = testing::ReadCsv(run + "/eval.csv");
  ASSERT_GE(eval.rows.size(), 2u) << testing::Slurp(run + "/eval.csv");
  EXPECT_EQ(eval.At(0, "online"), 0);
  EXPECT_EQ(eval.At(eval.rows.size() - 1, "step"), 200);
  EXPECT_EQ(eval.At(eval.rows.size() - 1, "online"), 1);
  EXPECT_EQ(eval.At(eval.rows.size() - 1, "actors"), 2);
  const auto c = testing::ReplayCounters(run + "/logs/replay.log");
  ASSERT_FALSE(c.empty()) << testing::Slurp(run + "/logs/replay.log");
  EXPECT_EQ(c.at("rejected"), 0);
  EXPECT_GE(c.at("limiter_inserts"), 100 - 16 - 64);
  // The replay makes room for every online transition beside the offline rows (launch passes
  // the run's online steps), so none of the dataset is overwritten within a run (FQL's buffer:
  // max(2M, N + 1) rows for N + 1M online). The rule, on a capacity below the data's 1200 rows:
  const auto replay =
      RunCommand(DFC_BINARY,
                 "replay --dataset " + data + " --env antmaze-medium-navigate-singletask-task1-v0" +
                     " --capacity 10 --online-rows 500 --tag ant-cap-" + std::to_string(getpid()) +
                     " --domain " + std::to_string(20 + (getpid() + 11) % 200),
                 "timeout -s INT 3");
  EXPECT_NE(replay.output.find("replay: capacity 1700 rows"), std::string::npos) << replay.output;
}

}  // namespace
}  // namespace dfc
