#include "deploy/inspect_cmd.h"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "learner/agent_checkpoint.h"

namespace dfc::deploy {
namespace {

struct Options {
  std::string checkpoint;
  std::vector<float> obs;
  std::vector<float> action;
  bool json = false;
};

nlohmann::json Summary(const std::vector<float>& sorted) {
  double mean = 0, sq = 0;
  for (float z : sorted) mean += z / static_cast<double>(sorted.size());
  for (float z : sorted) sq += (z - mean) * (z - mean) / static_cast<double>(sorted.size());
  return {{"quantiles", sorted}, {"mean", mean}, {"std", std::sqrt(sq)}};
}

int Run(const Options& o) {
  auto loaded = learner::LoadAgent(o.checkpoint);
  if (!loaded.ok()) {
    std::cerr << "dfc inspect: " << loaded.status().message() << std::endl;
    return 1;
  }
  learner::Agent& agent = *loaded->agent;
  const learner::AgentOptions& opt = agent.options();
  if (static_cast<int>(o.obs.size()) != opt.obs_dim ||
      static_cast<int>(o.action.size()) != opt.action_dim) {
    std::cerr << "dfc inspect: the checkpoint's agent takes observations of " << opt.obs_dim
              << " values and actions of " << opt.action_dim << "; given --obs with "
              << o.obs.size() << " and --action with " << o.action.size() << std::endl;
    return 2;
  }
  const learner::ReturnDistribution d = agent.Inspect(o.obs.data(), o.action.data());
  nlohmann::json out;
  if (d.main.empty()) {
    out["main"] = {{"mean", d.main_mean}};
  } else {
    out["main"] = Summary(d.main);
  }
  if (!d.flow.empty()) out["flow"] = Summary(d.flow);
  if (o.json) {
    std::cout << out.dump() << std::endl;
    return 0;
  }
  std::printf("%s agent, step %lld (%s)\n", agent.name(), static_cast<long long>(loaded->step),
              loaded->path.c_str());
  for (const char* critic : {"main", "flow"}) {
    if (!out.contains(critic)) continue;
    const auto& c = out[critic];
    std::printf("%-5s mean %.4f", critic, c["mean"].get<double>());
    if (c.contains("std")) {
      const auto q = c["quantiles"].get<std::vector<double>>();
      std::printf("  std %.4f  min %.4f  median %.4f  max %.4f  (%zu samples)",
                  c["std"].get<double>(), q.front(), q[q.size() / 2], q.back(), q.size());
    }
    std::printf("\n");
  }
  return 0;
}

}  // namespace

void AddInspectCommand(CLI::App& app) {
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "inspect",
      "The return distribution at (s, a) from each critic of a checkpoint: sorted "
      "quantiles, mean, std");
  cmd->add_option("--checkpoint", o->checkpoint,
                  "A checkpoint file, or a run directory (its latest checkpoint)")
      ->required();
  cmd->add_option("--obs", o->obs, "Observation values, comma separated")
      ->delimiter(',')
      ->required();
  cmd->add_option("--action", o->action, "Action values, comma separated")
      ->delimiter(',')
      ->required();
  cmd->add_flag("--json", o->json,
                R"(One object: {"main": {"quantiles", "mean", "std"}, "flow": {...}}; FQL: )"
                R"({"main": {"mean"}})");
  cmd->callback([o] { throw CLI::RuntimeError(Run(*o)); });
}

}  // namespace dfc::deploy
