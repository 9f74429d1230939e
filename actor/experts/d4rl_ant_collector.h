// D4RL's antmaze v2 data procedure (generate_ant_maze_datasets.py; docs/tasks.md section 10) with
// dfc's walker in place of D4RL's goal-reaching SAC policy:
//   goals    the data map's G cells (umaze (3,1); medium (2,6), (5,1), (6,5); large (1,6),
//            (3,5), (3,10), (5,2), (7,4), (7,6), (7,9)), each jittered U(0, 1) + U(0, 0.5) per
//            coordinate as the evaluation goal; a new one at every reset
//   starts   play: the S cell (1,1) with the reset's noise; diverse ("multistart"): a uniformly
//            random free cell plus U(0, 0.5) per coordinate (D4RL's "small positive jitter")
//   steering the BFS path's next cell centre plus U(0, 1) per coordinate, drawn when the path
//            enters a new cell, and the goal itself in the goal's cell; the walker gets the unit
//            vector toward it (D4RL's own policy got it scaled to norm 10)
//   noise    N(0, 0.2^2) on the walker's mode, clipped to [-1, 1]
//   episodes 1000 steps each, to their time limit (timeouts = 1 on the last step); the ant
//            keeps walking at its goal
//   labels   D4RL's relabelling: rewards = terminals = 1 where the next observation's xy lies
//            within 0.5 of the evaluation task's goal (its G cell's centre plus a jitter drawn
//            once per dataset, as the relabelling script's env), 0 on the last row
// Written as D4RL's HDF5 (observations, actions, rewards, terminals, timeouts, infos/qpos,
// infos/qvel, infos/goal), so LoadDataset reads ours as it reads theirs.
//
// Episode e is a pure function of (seed, e). Thread-safety: reentrant; progress from one thread.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "actor/envs/ant_maze_env.h"
#include "actor/policy_file.h"
#include "common/status.h"
#include "replay/datasets/hdf5_dataset.h"

namespace dfc::actor {

struct D4rlAntCollectOptions {
  bool diverse = false;  // multistart (umaze-diverse, medium-diverse, large-diverse)
  int episodes = 1000;   // x 1000 steps: D4RL's 1M samples
  int episode_steps = 1000;
  double noise = 0.2;
  std::uint64_t seed = 0;
  int threads = 1;
  std::function<void(int, int)> progress;
};

// The options for a D4RL name: diverse for "-diverse-", play for the others (umaze included).
D4rlAntCollectOptions DefaultD4rlAntCollectOptions(const AntMazeSpec& maze);

// `maze` must be a D4RL antmaze v2 task; `walker` a walker (actor/experts/walker.h). `goals`,
// when not null, receives each row's collection goal (infos/goal, N x 2).
StatusOr<replay::D4rlArrays> CollectD4rlAntMazeData(const AntMazeSpec& maze,
                                                    const PolicyFile& walker,
                                                    D4rlAntCollectOptions options,
                                                    std::vector<float>* goals = nullptr);

// Writes the arrays and their goal column as D4RL's HDF5, atomically (a temporary file beside
// `path`, fsynced, renamed over it).
Status SaveD4rlAntMaze(const std::string& path, const replay::D4rlArrays& arrays,
                       const std::vector<float>& goals);

}  // namespace dfc::actor
