// `dfc train`: single-process offline training of an agent on a dataset over the in-process replay
// table, with progress, CSV/JSONL metrics, atomic checkpoints and exact --resume.
#pragma once

#include <CLI/CLI.hpp>

namespace dfc::deploy {

void AddTrainCommand(CLI::App& app);

}  // namespace dfc::deploy
