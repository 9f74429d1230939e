// Task-mode manipulation envs for the experts' tests (the singletask env of a layout and task).
#pragma once

#include <memory>

#include "actor/envs/cube_env.h"
#include "actor/envs/manip_mjcf.h"
#include "actor/envs/manip_robot_mjcf.h"
#include "common/status.h"
#include "common/tasks/manip_tasks.h"

namespace dfc::actor::testing {

inline StatusOr<std::unique_ptr<ManipEnv>> MakeTaskEnv(const tasks::ManipLayout& layout, int task) {
  if (layout.family != tasks::ManipFamily::kCube) {
    return Status::Error("no task env for " + layout.scene + " in this tree yet");
  }
  DFC_ASSIGN_OR_RETURN(SharedModel model, CompileMjcf(ManipMjcf(layout, ""), layout.scene));
  DFC_ASSIGN_OR_RETURN(SharedModel arm, CompileMjcf(Ur5eArmMjcf(), "ur5e arm"));
  ManipEnvConfig c;
  c.name = layout.scene + "-play-singletask-task" + std::to_string(task) + "-v0";
  c.layout = &layout;
  c.task = task;
  c.model = model;
  c.arm_model = arm;
  return std::unique_ptr<ManipEnv>(std::make_unique<CubeEnv>(std::move(c)));
}

}  // namespace dfc::actor::testing
