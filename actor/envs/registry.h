// The envs of the task registry (common/tasks/task_registry.h): an Env by task name, for every
// name the registry says dfc simulates (its Body picks the point, the ant or the arm, its maze the
// layout; none: ant-xy-v0's open floor; the arm: its manipulation layout). Models are compiled
// once per maze layout and agent, or per manipulation layout, and shared by every env made from
// them.
//
// Thread-safety: MakeEnv / MakeMazeEnv may be called from any thread.
#pragma once

#include <memory>
#include <string>

#include "actor/envs/ant_maze_env.h"
#include "actor/envs/ant_xy_env.h"
#include "actor/envs/env.h"
#include "actor/envs/manip_env.h"
#include "actor/envs/point_maze_env.h"
#include "common/status.h"

namespace dfc::actor {

StatusOr<std::unique_ptr<Env>> MakeEnv(const std::string& name);
StatusOr<std::unique_ptr<PointMazeEnv>> MakeMazeEnv(const std::string& name,
                                                    MazeEnvOptions options = {});

StatusOr<std::unique_ptr<AntMazeEnv>> MakeAntMazeEnv(const std::string& name,
                                                     AntEnvOptions options = {});

// The compiled model of a maze layout ("medium", "tworoute", ...) with the point / the ant, cached.
StatusOr<SharedModel> MazeModel(const tasks::MazeMap& map);
StatusOr<SharedModel> AntMazeModel(const tasks::MazeMap& map);
StatusOr<SharedModel> OpenFloorAntModel();  // ant-xy-v0's

// Manipulation (docs/tasks.md, "The manipulation tasks"): the compiled model of a layout (the
// robot, its cubes, the scene's or puzzle's objects) and the arm-only model of the IK, each
// compiled once and cached; an env of a layout and task (1..5) under a name.
StatusOr<SharedModel> ManipModel(const tasks::ManipLayout& layout);
StatusOr<SharedModel> ManipArmModel();
StatusOr<std::unique_ptr<ManipEnv>> MakeManipEnvFor(const std::string& name,
                                                    const tasks::ManipLayout& layout, int task,
                                                    ManipEnvOptions options = {});
// The manipulation env called `name` (cube-*, scene-*, puzzle-*: its layout and task from the
// task registry).
StatusOr<std::unique_ptr<ManipEnv>> MakeManipEnv(const std::string& name,
                                                 ManipEnvOptions options = {});

// The compiled model and the physics steps per env step (5 for the mazes and the ant, 25 for
// manipulation) of task `name`,
// for benchmarks that time the parts of a step.
StatusOr<SharedModel> EnvModel(const std::string& name);
int EnvSubsteps(const std::string& name);

}  // namespace dfc::actor
