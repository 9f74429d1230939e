// The ant's walker: the Gaussian SAC policy, trained by dfc on ant-xy-v0, that drives the ant
// toward commanded directions when dfc collects ant-maze data (ant_maze_collector.h). dfc ships
// one (actor/experts/weights/ant-xy-walker.dfcpol; how it was trained: docs/results.md, "The
// ant's walker"); `dfc dataset generate --walker FILE` takes another.
// Thread-safety: free functions.
#pragma once

#include <memory>
#include <string>

#include "actor/policy_file.h"
#include "common/status.h"

namespace dfc::actor {

// The shipped walker in this source tree.
std::string DefaultWalkerPath();

// OK when `file` is a walker: a Gaussian policy of the ant-xy observation (29) to the ant's 8
// actions; otherwise what it is instead ("a one-step policy of 2 -> 2, not a walker (...)").
Status CheckWalker(const PolicyFile& file);

// Reads `path` (DefaultWalkerPath() when empty) and checks that it is a walker.
StatusOr<PolicyFile> LoadWalker(const std::string& path = "");

// The walker's network, acting at its mode (OGBench collects with temperature 0).
StatusOr<std::unique_ptr<LearnedPolicy>> MakeWalker(const PolicyFile& file);

// The walker's input for the ant's 29-float maze observation and a unit direction: the
// observation without xy, then the direction (ant-xy-v0's layout).
void WalkerInput(const float* ant_obs, double dx, double dy, float* input);

}  // namespace dfc::actor
