// `dfc dataset info`, `convert` and `generate`: inspect any dataset file dfc reads, rewrite it in
// another format (replay/datasets/load.h lists them), collect one of a simulated task.
#pragma once

#include <CLI/CLI.hpp>

namespace dfc::deploy {

void AddDatasetCommands(CLI::App& app);

}  // namespace dfc::deploy
