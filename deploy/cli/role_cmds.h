// The run's roles as commands, one process each, over Cyclone DDS (what `dfc launch` starts;
// on a cluster, start the roles by hand on their hosts with the same --domain / --tag /
// --dds-config):
//   dfc replay   the replay server (replay/replay_process.h)
//   dfc learner  the learner (learner/learner_process.h)
//   dfc actor    one actor (actor/actor_process.h)
// Each stops cleanly on SIGINT / SIGTERM or a stop command (the replay snapshots first) and
// exits 0; 1 on a runtime failure, 2 on a usage error.
#pragma once

#include <CLI/CLI.hpp>

namespace dfc::deploy {

void AddRoleCommands(CLI::App& app);

}  // namespace dfc::deploy
