// D4RL's antmaze v2 data procedure (generate_ant_maze_datasets.py and its maze env;
// docs/tasks.md, "D4RL's antmaze data: play and diverse") with dfc's walker in place of D4RL's
// goal-reaching SAC policy:
//   goals    the data map's G cells (umaze (3,1); medium (2,6), (5,1), (6,5); large (1,6),
//            (3,5), (3,10), (5,2), (7,4), (7,6), (7,9)), each jittered U(0, 1) + U(0, 0.5) per
//            coordinate as the evaluation goal; a new one at every reset
//   starts   multistart (D4RL's non_zero_reset), for every name but antmaze-umaze-v2 (the v2
//            files of umaze-diverse, medium-play, medium-diverse, large-play, large-diverse are
//            all "multistart_True"): a uniformly random free cell that is not a G cell of the
//            data map, at its centre plus U(0, 1) per coordinate (D4RL's U(0, 0.5) * 0.5 * 4),
//            clamped at >= 0 (no free cell's centre is negative, so the clamp never binds on
//            these maps); that xy replaces the reset's, it is not added to its U(-0.1, 0.1).
//            antmaze-umaze-v2: the S cell (1,1) with the reset's noise.
//   steering D4RL's waypoint controller (d4rl_waypoints.h: its int(1 + xy/4) cell, half a cell
//            off the centres, its BFS, the next cell's centre plus U(0, 1) redrawn every step,
//            the goal's xy from the goal's cell and the cells beside it); the walker gets the
//            unit vector toward the waypoint (D4RL's own policy got it scaled to norm 10)
//   noise    N(0, 0.2^2) on the walker's mode, clipped to [-1, 1]
//   episodes 1001 steps each (D4RL's step counter starts at 0 and its time limit fires at
//            ts >= 1000, so an episode is rows ts = 0 .. 1000, timeouts = 1 on the last); the
//            ant keeps walking at its goal. D4RL's 1M samples are 999 such episodes and a row;
//            dfc collects whole episodes (1000 of them by default)
//   rows     observations = the state before the action; infos/qpos, infos/qvel = the state
//            after it (D4RL reads env.physics.data after env.step); infos/goal = the episode's goal
//   labels   D4RL's relabelling: rewards = terminals = 1 where the next observation's xy lies
//            within 0.5 of the evaluation task's goal (its G cell's centre plus a jitter drawn
//            once per dataset, as the relabelling script's env), 0 on the last row
// Returned in memory in D4RL's layout (common/episodes.h), the goal column apart; the collector
// writes no file. `dfc dataset generate` (deploy/) writes them as D4RL's HDF5 (observations,
// actions, rewards, terminals, timeouts, infos/qpos, infos/qvel, infos/goal), so LoadDataset reads
// ours as it reads theirs.
//
// Episode e is a pure function of (seed, e). Thread-safety: reentrant; progress from one thread.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "actor/envs/ant_maze_env.h"
#include "actor/policy_file.h"
#include "common/episodes.h"
#include "common/status.h"

namespace dfc::actor {

struct D4rlAntCollectOptions {
  bool multistart = true;  // false: antmaze-umaze-v2 only
  int episodes = 1000;
  int episode_steps = 1001;
  double noise = 0.2;
  std::uint64_t seed = 0;
  int threads = 1;
  std::function<void(int, int)> progress;
};

// The options for a D4RL name: multistart for all but antmaze-umaze-v2.
D4rlAntCollectOptions DefaultD4rlAntCollectOptions(const AntMazeSpec& maze);

// `maze` must be a D4RL antmaze v2 task; `walker` a walker (actor/experts/walker.h). `goals`,
// when not null, receives each row's collection goal (infos/goal, N x 2); `waypoints`, when not
// null, the waypoint the walker was steered to at each row (N x 2; tests).
StatusOr<D4rlArrays> CollectD4rlAntMazeData(const AntMazeSpec& maze, const PolicyFile& walker,
                                            D4rlAntCollectOptions options,
                                            std::vector<float>* goals = nullptr,
                                            std::vector<float>* waypoints = nullptr);

// The G cells of D4RL's data-collection map of `map` ("umaze", "medium", "large").
std::vector<Cell> D4rlDataGoalCells(const std::string& map);

}  // namespace dfc::actor
