// Maze data collection as OGBench's generate_locomaze.py does it (docs/tasks.md, "The expert and
// data collection"), for every point maze, and the per-task collection of our showcase mazes:
//   navigate: start in a uniformly random free cell; the goal is a random vertex cell, re-drawn
//             whenever the point reaches it; the episode runs to its time limit (1001 steps).
//   stitch:   one goal exactly 4 BFS cells away for the whole 201-step episode (no new goal on
//             arrival: OGBench draws new goals for navigate only).
//   task:     start -> goal of the task; after arriving the expert holds the goal until the
//             time limit.
// Where the task has expert routes (maze_specs.h) the expert commits to one per episode,
// uniformly at random.
// The expert is MazeOracle's unit direction plus N(0, noise^2) per dimension, clipped to [-1, 1].
// Stored per step, as OGBench: the observation before the action, the noisy action, terminals =
// 1 on the episode's last stored step, qpos / qvel before the action; plus, for tasks whose
// rewards cannot be relabelled from qpos (risky), the step's reward and mask.
//
// Episode e is a pure function of (seed, e), so a dataset is the same for any thread count.
// Thread-safety: CollectMazeData is reentrant; the progress callback is called from one thread
// at a time.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "actor/envs/maze_specs.h"
#include "common/episodes.h"
#include "common/status.h"

namespace dfc::actor {

struct CollectOptions {
  DataKind kind = DataKind::kNavigate;
  int episodes = 0;  // 0: the kind's default (navigate 1000, giant 500; stitch 5000; task 200)
  int episode_steps =
      0;  // stored steps per episode; 0: navigate 1001 (giant 2001), stitch 201, task 401
  double noise = 0.5;  // OGBench's pointmaze sigma
  std::uint64_t seed = 0;
  int threads = 1;
  // Called after each finished episode with (episodes done, total).
  std::function<void(int, int)> progress;
};

// The defaults filled in for `spec`'s data kind.
CollectOptions DefaultCollectOptions(const MazeSpec& spec);

StatusOr<OgbenchEpisodes> CollectMazeData(const MazeSpec& spec, CollectOptions options);

// The route index an episode used (its expert's choice), for tests: the same
// derivation CollectMazeData uses.
int TaskEpisodeRoute(const MazeSpec& spec, std::uint64_t seed, int episode);

}  // namespace dfc::actor
