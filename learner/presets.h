// Named presets for RunConfig: the paper's per-task hyperparameters (with FQL's README flags and
// offline-to-online alphas; docs/presets.md, "Task presets") and compute scales.
//
// Two kinds, which compose in the order applied (`--preset ogbench/antmaze-large-navigate
// --preset cpu-small`):
//   - task presets ("ogbench/<env>", "d4rl/<task>") set exactly agent.alpha, agent.discount,
//     agent.q_agg, steps, and the offline-to-online run's o2o_offline_steps, online_steps and
//     o2o_alpha: the values the paper and FQL vary per task. Never widths or sample sizes.
//     agent.q_agg is FQL's ensemble aggregation: it is set to the table's value for fql and to
//     mean for the single-critic agents (dfc, fc, dc), so the preset reads the agent the config
//     names when it is applied (deploy/cli/config_flags.cc applies --agent and any --set agent=...
//     first, so the order of the flags does not matter).
//   - scale presets ("paper", "cpu-small") set exactly agent.hidden_dims, agent.num_return_samples,
//     agent.flow_steps and agent.batch_size: how much compute a step costs. Never alpha, discount,
//     q_agg or steps, so a scale never silently changes the task's hyperparameters.
// Presets never set env or dataset: the task suffix (-task1..5) and the file are the user's.
//
// The tables are immutable after static initialisation; every function is safe to call
// concurrently (ApplyPreset only writes the caller's config).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/status.h"
#include "learner/config.pb.h"

namespace dfc::learner {

// One row of the paper's per-task table.
struct TaskPreset {
  std::string name;    // "ogbench/antmaze-large-navigate", "d4rl/pen-cloned-v1"
  double alpha;        // offline distillation weight (FQL convention, see config.proto)
  double discount;     // gamma
  std::string q_agg;   // FQL's ensemble aggregation in the target: "mean" | "min"
  std::int64_t steps;  // offline gradient steps of an offline run
  // Alpha of an offline-to-online run (both phases) where FQL's README published one that differs
  // from the offline alpha; empty = keep the offline alpha (reading A17).
  std::optional<double> online_alpha;
  // An offline-to-online run's phases: FQL's 1M offline (D4RL too) and 1M online steps.
  std::int64_t o2o_offline_steps;
  std::int64_t online_steps;
  std::string note;  // source and caveats, shown by DescribePreset
};

// A compute scale.
struct ScalePreset {
  std::string name;  // "paper", "cpu-small"
  std::vector<int> hidden_dims;
  int num_return_samples;  // M
  int flow_steps;          // K
  int batch_size;
  std::string note;
};

// Every preset name: the task presets in table order, then the scales.
std::vector<std::string> PresetNames();

// The task preset or scale preset called `name`; nullptr when there is none of that kind.
const TaskPreset* FindTaskPreset(const std::string& name);
const ScalePreset* FindScalePreset(const std::string& name);

// Sets the preset's fields in `cfg` (the kind's fields, header comment) and appends `name` to
// cfg->preset (comma-separated). Unknown name: an error listing the known names, cfg unchanged.
Status ApplyPreset(RunConfig* cfg, const std::string& name);

// One paragraph: the values the preset sets, their source and caveats; empty for an unknown name.
std::string DescribePreset(const std::string& name);

}  // namespace dfc::learner
