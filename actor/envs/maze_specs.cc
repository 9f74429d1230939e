#include "actor/envs/maze_specs.h"

#include <regex>

#include "common/tasks/task_registry.h"

namespace dfc::actor {

StatusOr<MazeSpec> FindMazeSpec(const std::string& env_name) {
  static const std::regex ogbench(
      R"(pointmaze-(medium|large|giant|teleport)-(navigate|stitch)(-singletask(-task([1-5]))?)?-v0)");
  static const std::regex ours(R"(pointmaze-(tworoute|risky)-v0)");
  std::smatch m;
  MazeSpec spec;
  spec.env_name = env_name;
  if (std::regex_match(env_name, m, ogbench)) {
    spec.map = tasks::FindMazeMap(m[1]);
    const int task = m[5].matched ? std::stoi(m[5]) : 1;
    spec.start = spec.map->tasks[task - 1].init;
    spec.goal = spec.map->tasks[task - 1].goal;
    spec.data_kind = m[2] == "stitch" ? DataKind::kStitch : DataKind::kNavigate;
    if (m[1] == "teleport") {
      // OGBench's teleport maze: two inbound teleporters, three random exits.
      spec.teleporters = Teleporters{{{4, 6}, {5, 1}}, {{1, 7}, {6, 1}, {6, 10}}, 1.5};
      // Our collector's choice (docs/tasks.md section 5): half the episodes walk around the
      // teleporters, half follow the plain BFS through them, so the data holds both the
      // deterministic walk and the three-way gamble.
      spec.routes = {{"walk", spec.teleporters->inbound}, {"teleport", {}}};
    }
  } else if (std::regex_match(env_name, m, ours)) {
    spec.map = tasks::FindMazeMap(m[1]);
    spec.start = spec.map->tasks[0].init;
    spec.goal = spec.map->tasks[0].goal;
    spec.data_kind = DataKind::kTask;
    if (m[1] == "tworoute") {
      spec.routes = {{"left", {{1, 4}, {5, 4}}}, {"right", {{1, 2}, {5, 2}}}};
    } else {
      spec.risky = RiskyZone{{{1, 3}, {1, 4}, {1, 5}}, 0.02, 50.0};
      spec.routes = {{"shortcut", {{4, 4}}}, {"detour", {{1, 4}}}};
    }
  } else {
    std::string known;
    for (const std::string& name : MazeEnvNames()) known += "\n  " + name;
    return Status::Error("unknown env '" + env_name +
                         "'; the environments dfc simulates are:" + known);
  }
  // The registry's facts (episode length) are the single source for loaders and envs alike.
  DFC_ASSIGN_OR_RETURN(auto info, tasks::FindTask(env_name));
  spec.max_episode_steps = info.max_episode_steps;
  return spec;
}

std::vector<std::string> MazeEnvNames() {
  return {
      "pointmaze-medium-navigate-singletask-task1-v0 (medium, large, giant, teleport; "
      "task1..5; navigate or stitch)",
      "pointmaze-tworoute-v0 (ours: two equally short routes, multimodal actions)",
      "pointmaze-risky-v0 (ours: a risky shortcut beside a safe detour, multimodal returns)"};
}

}  // namespace dfc::actor
