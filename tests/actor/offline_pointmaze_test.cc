// The offline pipeline end to end on a task dfc simulates: generate a pointmaze-medium dataset
// with the scripted expert, write it as OGBench's npz, load it back (relabelled from qpos), train
// FQL with the cpu-small preset, and evaluate its one-step policy in the env with the same code
// the actors and `dfc eval` use. Seeded and deterministic (the GEMMs give the same bits on 1 and
// 2 threads); a learning check with a stated threshold, not a timing.
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <string>

#include "actor/envs/registry.h"
#include "actor/experts/maze_collector.h"
#include "actor/one_step_policy.h"
#include "actor/rollout.h"
#include "learner/agent_options.h"
#include "learner/agents/agent.h"
#include "learner/config.h"
#include "learner/policy_export.h"
#include "learner/presets.h"
#include "replay/datasets/load.h"
#include "replay/datasets/npz_dataset.h"
#include "replay/table.h"
#include "tests/support/temp_dir.h"

namespace dfc {
namespace {

TEST(OfflinePointmazeTest, FqlCpuSmallSolvesMediumTask1FromExpertDemos) {
  const std::string env_name = "pointmaze-medium-navigate-singletask-task1-v0";
  // Data: 100 noisy (sigma 0.5) expert episodes from the task's start to its goal, 500 steps
  // each (the expert arrives after ~200 and holds the goal): 50,000 transitions.
  auto spec = actor::FindMazeSpec(env_name);
  ASSERT_TRUE(spec.ok());
  actor::CollectOptions collect;
  collect.kind = actor::DataKind::kTask;
  collect.episodes = 100;
  collect.episode_steps = 501;
  collect.seed = 0;
  collect.threads = 2;
  auto raw = actor::CollectMazeData(*spec, collect);
  ASSERT_TRUE(raw.ok()) << raw.status().message();
  testing::ScopedTempDir dir;
  const std::string path = dir.path() + "/medium-task1-demos.npz";
  ASSERT_TRUE(replay::SaveOgbenchNpz(path, *raw).ok());
  auto data = replay::LoadDataset(path, env_name);
  ASSERT_TRUE(data.ok()) << data.status().message();
  ASSERT_EQ(data->size(), 100 * 500);

  learner::RunConfig cfg = learner::DefaultRunConfig();
  ASSERT_TRUE(learner::ApplyPreset(&cfg, "ogbench/pointmaze-medium-navigate").ok());
  ASSERT_TRUE(learner::ApplyPreset(&cfg, "cpu-small").ok());
  cfg.mutable_agent()->set_agent("fql");
  const learner::AgentOptions options =
      learner::AgentOptionsFromConfig(cfg, data->obs_dim, data->action_dim);
  auto agent = learner::MakeAgent(options);
  ASSERT_TRUE(agent.ok());
  replay::ReplayTable table(
      {.obs_dim = data->obs_dim, .action_dim = data->action_dim, .capacity = data->size()});
  ASSERT_TRUE(table.LoadOffline(*data).ok());
  Batch batch = table.MakeBatch(options.batch_size);
  learner::StepMetrics metrics;
  Rng sampler(7919);
  // 4,000 steps: measured 100 % success at 3,000 and 4,000 (55 % at 1,000; the policy is
  // still unstable around 2,000), about 20 s on this 2-core machine.
  for (int step = 0; step < 4000; ++step) {
    table.Sample(sampler, batch);
    ASSERT_TRUE((*agent)->TrainStep(batch, metrics).ok()) << "step " << step;
  }

  auto env = actor::MakeEnv(env_name);
  ASSERT_TRUE(env.ok());
  actor::OneStepPolicy policy(options.obs_dim, options.action_dim,
                              learner::ActingPolicySpec(options));
  auto weights = learner::ExportPolicy(**agent);
  ASSERT_TRUE(weights.ok());
  ASSERT_TRUE(policy.SetWeights(weights->weights.data(), weights->weights.size()).ok());
  const actor::EvalSummary s = actor::Evaluate(**env, policy, 50, /*seed=*/100);
  std::printf("FQL cpu-small, 4000 steps: success %.1f +- %.1f, return %.1f\n", s.success,
              s.success_std, s.mean_return);
  // The expert's own success from the noisy start is 100 %; a policy that has not learned
  // anything scores 0 (the goal is 14 cells away). 70 % leaves room for seeds and hosts while
  // failing any broken link in the chain (labels, loader, agent, export, env).
  EXPECT_GE(s.success, 70.0) << "mean return " << s.mean_return;
  EXPECT_GT(s.mean_return, -600.0);
}

}  // namespace
}  // namespace dfc
