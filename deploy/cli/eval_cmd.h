// `dfc eval`: a trained policy's evaluation episodes in a simulated task: success rate x 100 with
// its std over episodes (OGBench's metric) and the mean return, optionally the trajectories to an
// npz file (OGBench's layout, loadable and plottable). The loop is actor::Evaluate, the one the
// actors run for evaluation requests, on the acting policy of a checkpoint (any agent:
// learner/trainer/acting_policy.h) or of a policy file (actor/policy_file.h), deterministic where
// the policy has a mode (SAC).
#pragma once

#include <CLI/CLI.hpp>

namespace dfc::deploy {

void AddEvalCommand(CLI::App& app);

}  // namespace dfc::deploy
