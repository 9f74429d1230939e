// `dfc dataset generate`: a dataset of one of dfc's simulated tasks, collected by the task's
// scripted expert (actor/experts/maze_collector.h) and written in OGBench's npz layout, so the
// same loader reads ours and OGBench's files.
#pragma once

#include <CLI/CLI.hpp>

namespace dfc::deploy {

void AddDatasetGenerateCommand(CLI::App& dataset);

}  // namespace dfc::deploy
