// `dfc bench replay`: the replay table's sampling rate (batches of 256, obs 29 / action 8 as in
// antmaze) alone and with a concurrent appender, and snapshot write / read throughput, each beside
// a baseline measured in the same run (a plain memcpy of the same bytes); and the ingest of 64-row
// batches with the write-ahead log off and on (replay_wal_cases.h), the log-off case its baseline.
#pragma once

#include <CLI/CLI.hpp>

namespace dfc::deploy {

void AddBenchReplayCommand(CLI::App& bench);

}  // namespace dfc::deploy
