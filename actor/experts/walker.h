// The ant's walker: the Gaussian SAC policy, trained by dfc on ant-xy-v0, that drives the ant
// toward commanded directions when dfc collects ant-maze data (ant_maze_collector.h). dfc ships
// one (actor/experts/weights/ant-xy-walker.dfcpol; how it was trained: docs/results.md, "The
// ant's walker"); `dfc dataset generate --walker FILE` takes another.
// Thread-safety: free functions.
#pragma once

#include <string>

#include "actor/policy_file.h"
#include "common/status.h"

namespace dfc::actor {

// The shipped walker in this source tree.
std::string DefaultWalkerPath();

// Reads `path` (DefaultWalkerPath() when empty) and checks that it is a walker: a Gaussian policy
// of the ant-xy observation (29) to the ant's 8 actions.
StatusOr<PolicyFile> LoadWalker(const std::string& path = "");

}  // namespace dfc::actor
