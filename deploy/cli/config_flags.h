// The run-config flags every training command shares (`dfc train`, `dfc learner`, `dfc launch`):
// --config FILE, --preset P (repeatable, in order), --agent, --dataset, --env, --set k=v
// (repeatable, last), and the rule that builds a RunConfig from them: the defaults, then the
// file, the presets, the named flags and the overrides, then Validate. A resumed run reads the
// effective config its run directory holds instead (overrides still apply: e.g. more steps).
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "common/status.h"
#include "learner/config.pb.h"

namespace dfc::deploy {

struct ConfigFlags {
  std::string agent;
  std::string dataset;
  std::string env;
  std::string config_file;
  std::vector<std::string> presets;
  std::vector<std::string> sets;
};

// Adds the flags to `cmd` (the help texts name what each does).
void AddConfigFlags(CLI::App& cmd, ConfigFlags& flags);

// The config those flags describe. `resume_from`: a run directory's config.txt to start from
// instead (for --resume). Errors are usage errors (a bad preset, field or value).
StatusOr<learner::RunConfig> BuildRunConfig(const ConfigFlags& flags,
                                            const std::string& resume_from = "");

}  // namespace dfc::deploy
