#include "deploy/cli/eval_cmd.h"

#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "actor/envs/registry.h"
#include "actor/policy_file.h"
#include "actor/rollout.h"
#include "common/log/progress.h"
#include "common/nn/matmul_precision.h"
#include "common/nn/precision_notice.h"
#include "common/perf/stats.h"
#include "common/tasks/goal_conditioned.h"
#include "common/tasks/task_table.h"
#include "deploy/cli/command.h"
#include "learner/agent_checkpoint.h"
#include "learner/trainer/acting_policy.h"
#include "replay/datasets/npz_dataset.h"

namespace dfc::deploy {
namespace {

struct Options {
  std::string checkpoint;
  std::string policy;
  std::string env;
  int episodes = 50;
  std::uint64_t seed = 0;
  std::string trajectories;
  bool json = false;
  std::string matmul_precision;  // empty: the checkpoint's run's (fp32 for a policy file)
};

constexpr char kCommand[] = "eval";

// What is evaluated: a checkpoint's acting policy or a policy file's.
struct Source {
  std::unique_ptr<actor::LearnedPolicy> policy;
  std::string env;   // the run's / the file's task
  std::string path;  // the file read
  std::int64_t step = 0;
  // What the policy forward runs in, and why: the actors' precision (the run's
  // agent.matmul_precision) unless --matmul-precision says otherwise.
  nn::MatmulPrecision precision = nn::MatmulPrecision::kFp32;
  std::string precision_source;
};

// The precision `dfc eval` acts in: --matmul-precision, else the run's (a checkpoint), else fp32
// (a policy file records none).
void ChoosePrecision(const Options& o, nn::MatmulPrecision run, const char* run_source,
                     Source& src) {
  if (!o.matmul_precision.empty() && nn::ParseMatmulPrecision(o.matmul_precision, &src.precision)) {
    src.precision_source = "--matmul-precision";
  } else {
    src.precision = run;
    src.precision_source = run_source;
  }
  src.policy->set_matmul_precision(src.precision);
}

StatusOr<Source> LoadSource(const Options& o) {
  Source src;
  if (!o.policy.empty()) {
    DFC_ASSIGN_OR_RETURN(actor::PolicyFile file, actor::ReadPolicyFile(o.policy));
    DFC_ASSIGN_OR_RETURN(src.policy, actor::MakePolicy(file));
    src.env = file.env;
    src.path = o.policy;
    src.step = file.step;
    ChoosePrecision(o, nn::MatmulPrecision::kFp32, "fp32: a policy file records no precision", src);
    return src;
  }
  DFC_ASSIGN_OR_RETURN(auto loaded, learner::LoadAgent(o.checkpoint));
  DFC_ASSIGN_OR_RETURN(src.policy, learner::MakeActingPolicy(*loaded.agent));
  src.env = loaded.config.env();
  src.path = loaded.path;
  src.step = loaded.step;
  ChoosePrecision(o, loaded.agent->options().matmul_precision,
                  "the run's agent.matmul_precision, as its actors", src);
  return src;
}

int Run(const Options& o) {
  if (o.checkpoint.empty() == o.policy.empty()) {
    return Fail(kCommand, "give --checkpoint RUN or --policy FILE (exactly one)", 2);
  }
  DFC_ASSIGN_OR_FAIL(auto loaded, LoadSource(o), kCommand, 1);
  const std::string env_name = o.env.empty() ? loaded.env : o.env;
  if (env_name.empty()) {
    return Fail(kCommand,
                "the policy's run names no env; give one with --env (e.g. "
                "pointmaze-medium-navigate-singletask-task1-v0)",
                2);
  }
  if (Status gc = tasks::RefuseGoalConditioned(env_name, kCommand); !gc.ok()) {
    return Fail(kCommand, gc.message(), 2);
  }
  DFC_ASSIGN_OR_FAIL(const auto env, actor::MakeEnv(env_name), kCommand, 2);
  actor::LearnedPolicy& policy = *loaded.policy;
  const actor::EnvSpec& spec = env->spec();
  if (spec.obs_dim != policy.obs_dim() || spec.action_dim != policy.action_dim()) {
    return Fail(kCommand,
                "the policy takes observations of " + std::to_string(policy.obs_dim()) +
                    " and gives actions of " + std::to_string(policy.action_dim()) + " values; " +
                    env_name + " has " + std::to_string(spec.obs_dim) + " and " +
                    std::to_string(spec.action_dim) + ": pick the env the agent was trained on",
                2);
  }
  policy.set_deterministic(true);  // SAC's mode, as OGBench's evaluation (temperature 0)
  const std::string precision = nn::DescribePrecision(loaded.precision);
  if (auto notice = nn::TakePrecisionFallbackNotice(loaded.precision)) {
    std::fprintf(stderr, "%s: %s\n", kCommand, notice->c_str());
  }

  if (!o.json) {
    std::fprintf(stderr, "evaluating %s (step %lld) on %s: %d episodes\n", loaded.path.c_str(),
                 static_cast<long long>(loaded.step), env_name.c_str(), o.episodes);
  }
  replay::OgbenchEpisodes trajectories;
  logging::Progress progress("episodes", o.episodes);
  progress.set_unit("episodes");
  perf::Stopwatch sw;
  const actor::EvalSummary s = actor::Evaluate(*env, policy, o.episodes, o.seed,
                                               o.trajectories.empty() ? nullptr : &trajectories,
                                               [&](int done, int) { progress.Update(done); });
  progress.Finish();
  if (!o.trajectories.empty()) {
    const Status w = replay::SaveOgbenchNpz(o.trajectories, trajectories);
    if (!w.ok()) return Fail(kCommand, w.message());
  }
  if (o.json) {
    nlohmann::json j = {{"env", env_name},
                        {"checkpoint", loaded.path},
                        {"step", loaded.step},
                        {"episodes", s.episodes},
                        {"success", s.success},
                        {"success_std", s.success_std},
                        {"return_mean", s.mean_return},
                        {"return_std", s.return_std},
                        {"length_mean", s.mean_length},
                        {"precision", precision},
                        {"seconds", sw.Seconds()}};
    if (!o.trajectories.empty()) j["trajectories"] = o.trajectories;
    std::cout << j.dump() << std::endl;
    return 0;
  }
  std::printf("env         %s\n", env_name.c_str());
  std::printf("checkpoint  %s (step %lld)\n", loaded.path.c_str(),
              static_cast<long long>(loaded.step));
  std::printf("success     %.1f +- %.1f  (x 100, std over %d episodes)\n", s.success, s.success_std,
              s.episodes);
  std::printf("return      %.2f +- %.2f  (undiscounted)\n", s.mean_return, s.return_std);
  std::printf("length      %.1f steps\n", s.mean_length);
  std::printf("precision   %s (%s)\n", precision.c_str(), loaded.precision_source.c_str());
  if (!o.trajectories.empty()) std::printf("trajectories %s\n", o.trajectories.c_str());
  return 0;
}

}  // namespace

void AddEvalCommand(CLI::App& app) {
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "eval", "Evaluate a checkpoint's policy in a simulated task: success rate and return");
  cmd->add_option("--checkpoint", o->checkpoint, "Checkpoint file or run directory (its latest)");
  cmd->add_option("--policy", o->policy,
                  "Or a policy file (.dfcpol, `dfc export-policy`), e.g. the ant's walker "
                  "actor/experts/weights/ant-xy-walker.dfcpol");
  cmd->add_option("--env", o->env,
                  "Task to evaluate in (default: the run's env), one dfc simulates: " +
                      tasks::TaskNamesHelp(tasks::Capability::kSimulate) +
                      "; OGBench mazes and manipulation tasks by their singletask names, never "
                      "the goal-conditioned ...-navigate-v0 / ...-stitch-v0 / ...-play-v0 / "
                      "...-noisy-v0");
  cmd->add_option("--episodes", o->episodes, "Evaluation episodes (FQL / OGBench: 50)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "Seed of the episodes' starts and the policy's noise")
      ->capture_default_str();
  cmd->add_option("--trajectories", o->trajectories,
                  "Also write the episodes to this .npz (OGBench layout; `dfc plot trajectories` "
                  "draws it)");
  cmd->add_option("--matmul-precision", o->matmul_precision,
                  "Precision of the policy forward: fp32 or bf16_inference (bf16 inputs, float32 "
                  "sums, where the kernel set has bf16 dot products; else fp32 and a line says "
                  "so). Default: the run's agent.matmul_precision, which its actors use; fp32 "
                  "for a policy file")
      ->check(CLI::IsMember({"fp32", "bf16_inference"}));
  cmd->add_flag("--json", o->json,
                "One JSON object: env, episodes, success, success_std, return_mean, return_std, "
                "length_mean, precision (kernel set / precision)");
  OnRun(cmd, [o] { return Run(*o); });
}

}  // namespace dfc::deploy
