#include "deploy/cli/export_policy_cmd.h"

#include <cstdio>
#include <memory>
#include <string>

#include "actor/policy_file.h"
#include "deploy/cli/command.h"
#include "learner/agent_checkpoint.h"
#include "learner/policy_export.h"

namespace dfc::deploy {
namespace {

struct Options {
  std::string checkpoint;
  std::string out;
};

constexpr char kCommand[] = "export-policy";

int Run(const Options& o) {
  DFC_ASSIGN_OR_FAIL(auto loaded, learner::LoadAgent(o.checkpoint), kCommand, 1);
  DFC_ASSIGN_OR_FAIL(auto exported, learner::ExportPolicy(*loaded.agent), kCommand, 1);
  const learner::AgentOptions& a = loaded.agent->options();
  actor::PolicyFile f;
  f.kind = exported.kind;
  f.obs_dim = a.obs_dim;
  f.action_dim = a.action_dim;
  f.hidden = exported.spec.hidden;
  f.layer_norm = exported.spec.layer_norm;
  f.env = loaded.config.env();
  f.source = loaded.path;
  f.step = loaded.step;
  f.weights.assign(exported.weights.begin(), exported.weights.end());
  if (Status s = actor::WritePolicyFile(o.out, f); !s.ok()) return Fail(kCommand, s.message());
  std::printf("%s: %s policy of %s (step %lld), %zu weights, for %s\n", o.out.c_str(),
              PolicyKindName(f.kind), loaded.agent->name(), static_cast<long long>(f.step),
              f.weights.size(), f.env.empty() ? "(no env named)" : f.env.c_str());
  return 0;
}

}  // namespace

void AddExportPolicyCommand(CLI::App& app) {
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "export-policy", "Write a checkpoint's acting policy alone to a small policy file (.dfcpol)");
  cmd->add_option("--checkpoint", o->checkpoint, "Checkpoint file or run directory (its latest)")
      ->required();
  cmd->add_option("--out", o->out, "The policy file to write (atomically)")->required();
  OnRun(cmd, [o] { return Run(*o); });
}

}  // namespace dfc::deploy
