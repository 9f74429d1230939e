// `dfc launch`: a whole offline-to-online run on this host — the replay server, the learner and
// N actors as separate processes over Cyclone DDS — or only the roles named (--roles) for a run
// spread over several hosts. One run directory holds the config, metrics, evaluations,
// checkpoints, the replay snapshot and one log per process (logs/<role>.log). The launcher
// restarts a dead actor with a new incarnation (and a dead learner from its checkpoint, a dead
// replay from its snapshot), prints the run's progress from the processes' status, and stops
// everything cleanly on Ctrl-C / SIGTERM or when the learner is done.
#pragma once

#include <CLI/CLI.hpp>

namespace dfc::deploy {

void AddLaunchCommand(CLI::App& app);

}  // namespace dfc::deploy
