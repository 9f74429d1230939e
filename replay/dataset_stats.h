// Summary statistics of a Dataset, for `dfc dataset info`: sizes, reward and per-episode return
// statistics, mask mean, and the fraction of episodes that reach a terminal state (mask 0: a
// success in the goal-reaching tasks dfc ships).
#pragma once

#include <cstdint>

#include "replay/dataset.h"

namespace dfc::replay {

struct Moments {
  double mean = 0, std = 0, min = 0, max = 0;
};

struct DatasetStats {
  std::int64_t transitions = 0;
  std::int64_t episodes = 0;
  Moments reward;
  Moments episode_return;  // undiscounted sum of rewards per episode
  Moments episode_length;
  double mask_mean = 0;
  double success_fraction = 0;  // episodes with at least one mask == 0 transition
  double action_abs_max = 0;
};

DatasetStats ComputeStats(const Dataset& d);

}  // namespace dfc::replay
