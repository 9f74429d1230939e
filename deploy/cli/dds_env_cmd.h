// `dfc dds-env`: the shell lines that make Cyclone's DDS tools join a run started by hand (dfc
// launch prints the same lines for its own runs).
#pragma once

#include <CLI/CLI.hpp>

namespace dfc::deploy {

void AddDdsEnvCommand(CLI::App& app);

}  // namespace dfc::deploy
