// `dfc bench step`: time per gradient step of an agent at the paper's size (obs 29, action 8,
// batch 256, [512]x4, M 51, K 10 unless --preset / --set say otherwise), GFLOP per step and the
// achieved GFLOP/s against the FMA peak measured in the same run, for 1 and 2 threads.
#pragma once

#include <CLI/CLI.hpp>

namespace dfc::deploy {

void AddBenchStepCommand(CLI::App& bench);

}  // namespace dfc::deploy
