// `dfc bench replay`: the replay table's sampling rate (batches of 256, obs 29 / action 8 as in
// antmaze) alone and with a concurrent appender, and snapshot write / read throughput, each beside
// a baseline measured in the same run (a plain memcpy of the same bytes).
#pragma once

#include <CLI/CLI.hpp>

namespace dfc::deploy {

void AddBenchReplayCommand(CLI::App& bench);

}  // namespace dfc::deploy
