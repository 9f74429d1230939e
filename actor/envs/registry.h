// The env registry: an Env by task name (maze_specs.h lists the names). Models are compiled once
// per maze layout and shared by every env made from it.
//
// Thread-safety: MakeEnv / MakeMazeEnv may be called from any thread.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "actor/envs/env.h"
#include "actor/envs/point_maze_env.h"
#include "common/status.h"

namespace dfc::actor {

StatusOr<std::unique_ptr<Env>> MakeEnv(const std::string& name);
StatusOr<std::unique_ptr<PointMazeEnv>> MakeMazeEnv(const std::string& name,
                                                    MazeEnvOptions options = {});

// The compiled model of a maze layout ("medium", "tworoute", ...), cached.
StatusOr<SharedModel> MazeModel(const tasks::MazeMap& map);

// Names for help texts.
std::vector<std::string> EnvNames();

}  // namespace dfc::actor
