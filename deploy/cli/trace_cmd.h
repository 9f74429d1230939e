// `dfc trace`: one gradient step written out whole (learner/step_trace.h) for the independent
// PyTorch reference in tests/reference/ to recompute.
#pragma once

#include <CLI/CLI.hpp>

namespace dfc::deploy {

void AddTraceCommand(CLI::App& app);

}  // namespace dfc::deploy
