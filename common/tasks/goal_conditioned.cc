#include "common/tasks/goal_conditioned.h"

#include <regex>

namespace dfc::tasks {
namespace {

// The maze names OGBench publishes goal-conditioned data for (task_registry.h's known names).
const std::regex& GoalConditioned() {
  static const std::regex re(
      R"(((pointmaze|antmaze)-(medium|large|giant|teleport)-(navigate|stitch))-v0)");
  return re;
}

}  // namespace

bool IsGoalConditionedName(const std::string& name) {
  return std::regex_match(name, GoalConditioned());
}

std::vector<std::string> SingletaskVariants(const std::string& name) {
  std::smatch m;
  if (!std::regex_match(name, m, GoalConditioned())) return {};
  std::vector<std::string> variants;
  for (int task = 1; task <= 5; ++task) {
    variants.push_back(m[1].str() + "-singletask-task" + std::to_string(task) + "-v0");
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
