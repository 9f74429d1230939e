// What every maze data collector shares (maze_collector.h, ant_maze_collector.h,
// d4rl_ant_collector.h): OGBench's dataset sizes, an episode's seed as a pure function of (run
// seed, episode), picks and
// BFS rings of cells, the per-episode rows, and the OpenMP loop that runs the episodes on one
// worker (env, expert) per thread, so a dataset is the same for any thread count.
// Thread-safety: ParallelEpisodes calls `run` concurrently on distinct workers and episodes, and
// `progress` from one thread at a time; the rest are plain functions.
#pragma once

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <functional>
#include <vector>

#include "actor/envs/maze_grid.h"
#include "actor/envs/maze_specs.h"
#include "common/episodes.h"
#include "common/rng.h"
#include "common/status.h"

namespace dfc::actor {

// Episodes and stored steps per episode of a dataset.
struct DataShape {
  int episodes = 0;
  int episode_steps = 0;
};

// OGBench's sizes (data_gen_scripts/commands.sh; docs/tasks.md), the same for the point and the
// ant: navigate 1000 x 1001 steps, 500 x 2001 in the giant maze (1M either way); stitch
// 5000 x 201 in every maze. kTask is ours (point mazes only): 200 x 401.
inline DataShape OgbenchDataShape(const tasks::MazeMap* map, DataKind kind) {
  const bool giant = map != nullptr && map->name == "giant";
  switch (kind) {
    case DataKind::kNavigate:
      return giant ? DataShape{500, 2001} : DataShape{1000, 1001};
    case DataKind::kStitch:
      return {5000, 201};
    case DataKind::kTask:
      break;
  }
  return {200, 401};
}

// The seed of episode `episode` of a run seeded `seed`; `salt` keeps collectors' streams apart.
inline std::uint64_t EpisodeSeed(std::uint64_t seed, int episode, std::uint64_t salt) {
  Rng mixer(seed ^ (salt * static_cast<std::uint64_t>(episode + 1)));
  return mixer.Next();
}

template <typename T>
const T& Pick(const std::vector<T>& v, Rng& rng) {
  return v[rng.Next() % v.size()];
}

// The free cells exactly `hops` BFS steps from `from` (OGBench's stitch goals).
inline std::vector<Cell> CellsAtHops(const MazeGrid& grid, Cell from, int hops) {
  const std::vector<int> dist = grid.Distances(from);
  std::vector<Cell> exact;
  for (const Cell c : grid.FreeCells()) {
    if (dist[grid.Index(c)] == hops) exact.push_back(c);
  }
  return exact;
}

// One episode's stored rows in OGBench's layout; rewards and masks only for tasks whose rewards
// cannot be relabelled from qpos.
struct EpisodeRows {
  std::vector<float> obs, actions, qpos, qvel, rewards, masks;
  std::vector<std::uint8_t> terminals;
};

// Appends the episodes to `raw` in order, freeing each as it goes.
inline void AppendEpisodes(std::vector<EpisodeRows>& episodes, OgbenchEpisodes& raw) {
  auto append = [](auto& to, const auto& from) { to.insert(to.end(), from.begin(), from.end()); };
  for (EpisodeRows& e : episodes) {
    append(raw.observations, e.obs);
    append(raw.actions, e.actions);
    append(raw.qpos, e.qpos);
    append(raw.qvel, e.qvel);
    append(raw.rewards, e.rewards);
    append(raw.masks, e.masks);
    append(raw.terminals, e.terminals);
    e = EpisodeRows{};
  }
}

// Episodes 0 .. episodes-1 on up to `threads` OpenMP threads: each thread makes its worker with
// make_worker() (a StatusOr; the first error is returned), then run(worker, e) collects episode
// e; progress(done, total) follows each finished episode.
template <typename MakeWorker, typename Run>
Status ParallelEpisodes(int episodes, int threads, const std::function<void(int, int)>& progress,
                        MakeWorker make_worker, Run run) {
  std::atomic<int> done{0};
  Status error = Status::Ok();
  bool failed = false;
#pragma omp parallel num_threads(std::max(1, std::min(threads, episodes)))
  {
    auto worker = make_worker();
    if (!worker.ok()) {
#pragma omp critical(dfc_collect_error)
      if (!failed) {
        failed = true;
        error = worker.status();
      }
    }
#pragma omp for schedule(dynamic, 1)
    for (int e = 0; e < episodes; ++e) {
      if (!worker.ok()) continue;
      run(*worker, e);
      const int finished = done.fetch_add(1) + 1;
      if (progress) {
#pragma omp critical(dfc_collect_progress)
        progress(finished, episodes);
      }
    }
  }
  return error;
}

}  // namespace dfc::actor
