// `dfc inspect`: the return distribution a trained agent's critics give one state-action pair.
#pragma once

#include <CLI/CLI.hpp>

namespace dfc::deploy {

void AddInspectCommand(CLI::App& app);

}  // namespace dfc::deploy
