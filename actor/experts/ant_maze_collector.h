// Ant-maze data as OGBench's generate_locomaze.py collects it (docs/tasks.md, "Ant-maze data: the
// walker steered by the BFS oracle"): the walker (a Gaussian SAC policy trained on ant-xy-v0, taken
// at its mode) is driven by MazeOracle's BFS subgoals, and Gaussian noise N(0, noise^2) is added to
// its actions, clipped to [-1, 1]:
//   walker input = the ant's observation without xy (qpos[2:15] ++ qvel) ++ the unit vector from
//                  the torso toward the oracle's subgoal (the centre of the next cell on the BFS
//                  path; the goal cell's centre inside it)
//   navigate: start in a uniformly random free cell; the goal a random vertex cell (xy noise
//             U(-1, 1) per coordinate, as every OGBench goal), re-drawn whenever the ant reaches
//             it; 1000 episodes of 1001 steps (giant: 500 episodes of 2001, OGBench's
//             commands.sh)
//   stitch:   one goal exactly 4 BFS cells from the start, kept for the whole episode; 5000
//             episodes of 201 steps
// Episodes run to their time limit (no termination at the goal, none when the ant flips). Stored
// per step: the observation before the action, the noisy action, terminals = 1 on the episode's
// last step, qpos / qvel before the action; OGBench's layout (common/episodes.h),
// which `dfc dataset generate` writes as OGBench's npz.
//
// Episode e is a pure function of (seed, e): a dataset is the same for any thread count.
// Thread-safety: CollectAntMazeData is reentrant; the progress callback is called from one thread
// at a time.
#pragma once

#include <cstdint>
#include <functional>

#include "actor/envs/ant_maze_env.h"
#include "actor/envs/maze_specs.h"
#include "actor/policy_file.h"
#include "common/episodes.h"
#include "common/status.h"

namespace dfc::actor {

struct AntCollectOptions {
  DataKind kind = DataKind::kNavigate;  // navigate or stitch
  int episodes = 0;                     // 0: navigate 1000 (giant 500), stitch 5000
  int episode_steps = 0;                // 0: navigate 1001 (giant 2001), stitch 201
  double noise = 0.2;                   // OGBench's ant sigma
  std::uint64_t seed = 0;
  int threads = 1;
  std::function<void(int, int)> progress;  // (episodes done, total), after each episode
};

// The defaults for `maze` (its name's navigate / stitch, the giant maze's fewer, longer episodes).
AntCollectOptions DefaultAntCollectOptions(const AntMazeSpec& maze);
// The defaults for `kind` (navigate or stitch) in `maze`'s maze, whatever its name says.
AntCollectOptions AntKindDefaults(const AntMazeSpec& maze, DataKind kind);

// `walker` must be a Gaussian policy of 29 inputs and 8 actions (dfc's shipped walker, or one of
// `dfc export-policy`); anything else is an error that says so.
StatusOr<OgbenchEpisodes> CollectAntMazeData(const AntMazeSpec& maze, const PolicyFile& walker,
                                             AntCollectOptions options);

}  // namespace dfc::actor
