#include "actor/envs/maze_specs.h"

#include "common/tasks/task_registry.h"
#include "common/tasks/task_table.h"

namespace dfc::actor {

StatusOr<MazeSpec> FindMazeSpec(const std::string& env_name) {
  // The registry parses the name and says whether dfc simulates it; this adds the mechanics.
  DFC_ASSIGN_OR_RETURN(const tasks::TaskInfo info,
                       tasks::FindTaskFor(env_name, tasks::Capability::kSimulate));
  if (info.body != tasks::Body::kPoint) {
    return Status::Error(env_name + " is not a point maze; the point mazes dfc simulates:" +
                         tasks::TaskList(tasks::Capability::kSimulate));
  }
  MazeSpec spec;
  spec.env_name = env_name;
  spec.map = tasks::FindMazeMap(info.maze);
  spec.start = spec.map->tasks[info.task - 1].init;
  spec.goal = spec.map->tasks[info.task - 1].goal;
  spec.max_episode_steps = info.max_episode_steps;
  if (info.data_kind == tasks::DataKind::kTask) {
    spec.data_kind = DataKind::kTask;
  } else {
    spec.data_kind =
        info.data_kind == tasks::DataKind::kStitch ? DataKind::kStitch : DataKind::kNavigate;
  }
  if (info.maze == "teleport") {
    // OGBench's teleport maze: two inbound teleporters, three random exits.
    spec.teleporters = Teleporters{{{4, 6}, {5, 1}}, {{1, 7}, {6, 1}, {6, 10}}, 1.5};
    // Our collector's choice (docs/tasks.md, "Why the showcase tasks look the way they do"): half
    // the episodes walk around the teleporters, half follow the plain BFS through them, so the data
    // holds both the deterministic walk and the three-way gamble.
    spec.routes = {{"walk", spec.teleporters->inbound}, {"teleport", {}}};
  } else if (info.maze == "tworoute") {
    spec.routes = {{"left", {{1, 4}, {5, 4}}}, {"right", {{1, 2}, {5, 2}}}};
  } else if (info.maze == "risky") {
    spec.risky = RiskyZone{{{1, 3}, {1, 4}, {1, 5}}, 0.02, 50.0};
    spec.routes = {{"shortcut", {{4, 4}}}, {"detour", {{1, 4}}}};
  }
  return spec;
}

}  // namespace dfc::actor
