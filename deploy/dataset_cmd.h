// `dfc dataset info` and `dfc dataset convert`: inspect any dataset file dfc reads, and rewrite it
// in another format (replay/datasets/load.h lists them).
#pragma once

#include <CLI/CLI.hpp>

namespace dfc::deploy {

void AddDatasetCommands(CLI::App& app);

}  // namespace dfc::deploy
