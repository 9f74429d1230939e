#include "common/tasks/goal_conditioned.h"

#include "common/tasks/task_registry.h"

namespace dfc::tasks {

bool IsGoalConditionedName(const std::string& name) {
  const StatusOr<TaskInfo> info = FindTask(name);
  return info.ok() && info->goal_conditioned;
}

std::vector<std::string> SingletaskVariants(const std::string& name) {
  if (!IsGoalConditionedName(name)) return {};
  const std::string stem = name.substr(0, name.size() - std::string("-v0").size());
  std::vector<std::string> variants;
  for (int task = 1; task <= 5; ++task) {
    variants.push_back(stem + "-singletask-task" + std::to_string(task) + "-v0");
  }
  return variants;
}

Status RefuseGoalConditioned(const std::string& name, const std::string& command) {
  if (!IsGoalConditionedName(name)) return Status::Ok();
  std::string list;
  for (const std::string& v : SingletaskVariants(name)) list += "\n  " + v;
  return Status::Error(
      "dfc " + command + " does not take " + name +
      ": OGBench evaluates that name goal-conditioned (five goals given to the agent), and dfc's "
      "agents are not goal-conditioned, so a result under it would not be OGBench's. Name one "
      "of its singletask tasks instead (the same data, relabelled for that task's goal):" +
      list);
}

}  // namespace dfc::tasks
