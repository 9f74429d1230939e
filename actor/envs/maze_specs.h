// MazeSpec: everything that defines a point-maze task by name: its map, start and goal cells,
// success radius, episode length, and the optional mechanics of our showcase tasks (teleporters,
// a risky zone), plus the expert routes the data collectors choose between.
//
// The names are the task registry's (common/tasks/task_registry.cc parses them and says which
// dfc simulates); FindMazeSpec adds the mechanics below to its point mazes:
//   pointmaze-{medium,large,giant,teleport}-{navigate,stitch}[-singletask[-task1..5]]-v0
//       OGBench's point mazes (docs/tasks.md, "OGBench's point maze semantics"); a dataset name
//       without a task is task1. teleport: two inbound teleporters send the point to one of three
//       exits at random; its expert walks around them in half the episodes and goes through them in
//       the other half.
//   pointmaze-tworoute-v0   (ours) multimodal actions: from (1,3) to (5,3) around a 3x3 block,
//       two routes of equal length (8 cells); the expert picks one per episode at random, so at
//       the start a Gaussian policy averages "left" and "right" into the wall while a flow
//       policy keeps both.
//   pointmaze-risky-v0      (ours) multimodal returns: from (1,1) to (1,7). The row-1 corridor is
//       a 6-cell shortcut whose middle cells (1,3)-(1,5) are risky: each step taken from a risky
//       cell costs an extra 50 with probability 0.02 (about 60 steps there: no penalty 30 %,
//       one 36 %, two 22 %, three or more 12 %). The 12-cell detour below is safe. The shortcut
//       is better on average (about -180 vs -240 undiscounted) but its return is multimodal.
//       The expert takes either route with probability 1/2.
//
// Immutable data; thread-safe.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "actor/envs/maze_grid.h"
#include "common/status.h"
#include "common/tasks/maze_maps.h"

namespace dfc::actor {

struct Teleporters {
  std::vector<Cell> inbound;   // stepping within `radius` of one of these centres ...
  std::vector<Cell> outbound;  // ... lands on one of these centres, uniformly at random
  double radius = 1.5;
};

struct RiskyZone {
  std::vector<Cell> cells;
  double probability = 0;  // per step taken from a risky cell
  double penalty = 0;      // subtracted from that step's reward
};

// A route an expert can commit to for an episode: the BFS ignores `blocked` cells.
struct ExpertRoute {
  std::string name;
  std::vector<Cell> blocked;
};

// How a task's default dataset is collected (actor/experts/maze_collector.h).
enum class DataKind {
  kNavigate,  // OGBench navigate: random start, random vertex goals re-drawn on success
  kStitch,    // OGBench stitch: short episodes, goals 4 cells away
  kTask,      // ours: start -> goal of the task, a random expert route per episode
};

struct MazeSpec {
  std::string env_name;
  const tasks::MazeMap* map = nullptr;
  Cell start;
  Cell goal;
  double success_threshold = 1.0;
  int max_episode_steps = 1000;
  double start_noise = 1.0;  // start xy += U(-start_noise, start_noise) per coordinate
  std::optional<Teleporters> teleporters;
  std::optional<RiskyZone> risky;
  std::vector<ExpertRoute> routes;  // one per episode, uniformly; empty: OGBench's BFS oracle
  DataKind data_kind = DataKind::kNavigate;
};

// The point maze called `env_name`, or the registry's error listing the tasks dfc simulates.
StatusOr<MazeSpec> FindMazeSpec(const std::string& env_name);

}  // namespace dfc::actor
