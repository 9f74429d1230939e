// `dfc bench env`: environment steps per second, on 1 and 2 threads side by side: raw mj_step of
// the task's model (the physical limit), env steps (5 substeps + the env's own bookkeeping), and
// env steps with one-step-policy inference per step at the cpu-small and paper widths (what an
// actor does). Each thread owns its env and policy.
#pragma once

#include <CLI/CLI.hpp>

namespace dfc::deploy {

void AddBenchEnvCommand(CLI::App& bench);

}  // namespace dfc::deploy
