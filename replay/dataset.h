// Dataset: the transitions of an offline dataset as every loader returns them, before they enter
// the replay table. It is the dict FQL's data pipeline produces (observations, actions, rewards,
// next_observations, masks, terminals), in flat row-major float32 columns, plus qpos / qvel when
// the file has them. Loaders apply their format's conventions (docs/datasets.md, "Format
// conventions") and clip actions; nothing is normalised.
//
//   masks[i]     = 1 - terminated: 0 where the episode ended by reaching a terminal state
//                  (no bootstrap), 1 otherwise, including time-limit ends.
//   terminals[i] = 1 on the last transition of each episode (an episode boundary, for counting
//                  episodes and returns), whatever ended it.
//
// A plain value type; not thread-safe.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/columns.h"
#include "common/status.h"

namespace dfc::replay {

// Actions in datasets are clipped to this bound, as FQL does (avoids atanh / log-prob infinities
// downstream and matches the policy's clip).
inline constexpr float kActionClip = 1.0f - 1e-5f;

struct Dataset {
  std::string source;  // the file it came from
  std::string format;  // "d4rl_hdf5", "ogbench_npz", "minari", "npz", "hdf5", "snapshot"
  int obs_dim = 0;
  int action_dim = 0;
  int qpos_dim = 0;  // 0 when the file has no qpos
  int qvel_dim = 0;  // 0 when the file has no qvel
  // OGBench's scene / puzzle files: the width of their `button_states`, which the relabel read
  // (the states are not kept as a column); 0 elsewhere.
  int buttons = 0;

  // One vector per stored column (common/columns.h), rows x its width of Dims(): observations
  // and next_observations x obs_dim, actions x action_dim, rewards, masks and terminals one per
  // row, qpos x qpos_dim and qvel x qvel_dim (the state before the action; empty when 0).
#define DFC_DATASET_COLUMN(name, width) std::vector<float> name;
  DFC_STORED_COLUMNS(DFC_DATASET_COLUMN)
#undef DFC_DATASET_COLUMN

  // The widths of the columns (qpos / qvel 0 when the file has none).
  ColumnDims Dims() const;

  std::int64_t size() const { return static_cast<std::int64_t>(rewards.size()); }

  // Number of episodes: transitions with terminals == 1, plus one if the last transition is not
  // marked (a file cut mid-episode).
  std::int64_t episodes() const;

  // Checks that every column has size() rows of its width and that every value is finite
  // (columns of width 0 are absent and not checked). The error names the source, the column and
  // the first bad row.
  Status Validate() const;

  // Clips every action to [-kActionClip, kActionClip].
  void ClipActions();
};

}  // namespace dfc::replay
