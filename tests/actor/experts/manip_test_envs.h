// Task-mode manipulation envs for the experts' tests: the singletask env of a layout and task,
// as the registry makes it (actor/envs/registry.h).
#pragma once

#include <memory>
#include <string>

#include "actor/envs/registry.h"
#include "common/status.h"
#include "common/tasks/manip_tasks.h"

namespace dfc::actor::testing {

inline StatusOr<std::unique_ptr<ManipEnv>> MakeTaskEnv(const tasks::ManipLayout& layout, int task) {
  return MakeManipEnvFor(layout.scene + "-play-singletask-task" + std::to_string(task) + "-v0",
                         layout, task);
}

}  // namespace dfc::actor::testing
