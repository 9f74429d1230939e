#include "deploy/cli/config_flags.h"

#include "common/tasks/task_table.h"
#include "learner/agents/agent_registry.h"
#include "learner/config.h"
#include "learner/presets.h"

namespace dfc::deploy {

void AddConfigFlags(CLI::App& cmd, ConfigFlags& f) {
  cmd.add_option("--agent", f.agent, learner::AgentNames() + " (default: the config's, dfc)");
  cmd.add_option("--dataset", f.dataset, "Dataset file (any format `dfc dataset info` reads)");
  cmd.add_option(
      "--env", f.env,
      "Env name: checks dims, relabels OGBench rewards, evaluates; OGBench mazes and "
      "manipulation tasks by their singletask names (e.g. "
      "antmaze-large-navigate-singletask-task1-v0, cube-double-play-singletask-task1-v0), "
      "not the goal-conditioned dataset names (train and launch refuse those). "
      "Simulated: " +
          tasks::TaskNamesHelp(tasks::Capability::kSimulate));
  cmd.add_option("--config", f.config_file, "A RunConfig text file to start from");
  cmd.add_option("--preset", f.presets,
                 "Presets applied in order, e.g. ogbench/antmaze-large-navigate, cpu-small");
  cmd.add_option("--set", f.sets, "Override any config field: field=value (repeatable)");
}

StatusOr<learner::RunConfig> BuildRunConfig(const ConfigFlags& f, const std::string& resume_from) {
  learner::RunConfig cfg = learner::DefaultRunConfig();
  if (!resume_from.empty()) {
    auto loaded = learner::LoadRunConfigFile(resume_from);
    if (!loaded.ok()) {
      return Status::Error(loaded.status().message() + " (--resume needs the run's config)");
    }
    cfg = *loaded;
  } else {
    if (!f.config_file.empty()) {
      DFC_ASSIGN_OR_RETURN(auto loaded, learner::LoadRunConfigFile(f.config_file));
      cfg = loaded;
    }
    // The agent first: a task preset's q_agg depends on it (learner/presets.h). A --set that
    // names the agent wins over --agent, as it would after the presets.
    if (!f.agent.empty()) cfg.mutable_agent()->set_agent(f.agent);
    if (!f.presets.empty()) {
      learner::RunConfig scratch = cfg;
      for (const auto& a : f.sets) DFC_RETURN_IF_ERROR(learner::ApplyOverride(&scratch, a));
      cfg.mutable_agent()->set_agent(scratch.agent().agent());
    }
    for (const auto& p : f.presets) DFC_RETURN_IF_ERROR(learner::ApplyPreset(&cfg, p));
    if (!f.dataset.empty()) cfg.set_dataset(f.dataset);
    if (!f.env.empty()) cfg.set_env(f.env);
  }
  for (const auto& a : f.sets) DFC_RETURN_IF_ERROR(learner::ApplyOverride(&cfg, a));
  DFC_RETURN_IF_ERROR(learner::Validate(cfg));
  return cfg;
}

}  // namespace dfc::deploy
