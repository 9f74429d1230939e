// `dfc export-policy`: a checkpoint's acting policy alone, as a policy file (actor/policy_file.h):
// the small file dfc ships for the ant's walker, and what a user hands to `dfc eval --policy` or
// to `dfc dataset generate --walker` without the run's critics and optimizer state.
#pragma once

#include <CLI/CLI.hpp>

namespace dfc::deploy {

void AddExportPolicyCommand(CLI::App& app);

}  // namespace dfc::deploy
