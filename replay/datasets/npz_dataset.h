// Dataset loaders and writers for .npz files: OGBench's raw files and the generic layout (the dict
// FQL's data pipeline produces). Both return a replay::Dataset (dataset.h).
//
// LoadNpzDataset tells the two apart by their keys:
//   * "npz" (generic): has `rewards` and `next_observations`; also observations, actions and
//     terminals and / or masks. Loaded as is: masks = 1 - terminals when masks is missing;
//     terminals (episode boundaries) = observations[i+1] != next_observations[i] (and 1 on the
//     last row) when terminals is missing. Optional qpos / qvel are kept. The file's rewards are
//     used even when a task is given (the task only checks the dims): the file is already labelled.
//   * "ogbench_npz": observations, actions, terminals (1 on the last *stored* step of each
//     episode), qpos, qvel, maybe button_states (ignored). Loaded with ogbench.utils.load_dataset's
//     regular-mode semantics (docs/datasets.md, "Format conventions"): rows with terminals = 1
//     are dropped, the next observation is the following row, terminals = 1 on each trajectory's
//     last transition, qpos / qvel of the kept rows (the state before the action). Singletask
//     relabelling from the task's success rule on the current row's qpos: rewards = success - 1,
//     masks = 1 - success.
//     The task is the one given, else the one the file name names (OGBench's
//     `<env>.npz` / `<env>-val.npz`); without either, stored rewards and masks are used if the file
//     has them, else it is an error asking for --env.
// Every column becomes float32 (float64, bool and integer columns are converted; terminals and
// masks must hold only 0 and 1); (N, 1) rewards / masks / terminals are squeezed. An OGBench file
// whose last row is not marked terminal (cut mid-episode) is refused, as ogbench would misalign.
// Ragged first dims, wrong ranks, non-finite values, missing keys and dims that disagree with the
// task are errors naming the file, the key and what was expected; nothing is silently repaired.
// Actions are clipped (Dataset::ClipActions) after loading.
//
// Call order: any; each call opens, reads and closes its file. Thread-safe for distinct files
// (writers to the same path race only on which complete file wins the rename).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/status.h"
#include "common/tasks/task_registry.h"
#include "replay/dataset.h"

namespace dfc::replay {

// Loads `path` (see above). `task` may be null: then the file name is tried (tasks::FindTask on the
// base name without ".npz" and "-val"), then the env the file stores (`dfc_env`, see below).
StatusOr<Dataset> LoadNpzDataset(const std::string& path, const tasks::TaskInfo* task);

// Writes `d` in the generic layout (observations, actions, rewards, next_observations, masks,
// terminals as float32, plus qpos / qvel when the dims are set) so that LoadNpzDataset reads back
// the same columns with format "npz". Validates `d` first. Atomic (WriteNpz).
Status SaveNpzDataset(const Dataset& d, const std::string& path, bool compress = true);

// The raw OGBench layout, row per stored environment step: episodes one after another, each
// ending with a row whose terminal is set (that row's observation has no successor in the file).
// Data collectors Append steps; SaveOgbenchNpz writes them as OGBench's generators do.
struct OgbenchEpisodes {
  int obs_dim = 0;
  int action_dim = 0;
  int qpos_dim = 0;
  int qvel_dim = 0;
  std::vector<float> observations;      // rows x obs_dim
  std::vector<float> actions;           // rows x action_dim
  std::vector<std::uint8_t> terminals;  // rows; 1 on the last stored step of each episode
  std::vector<float> qpos;              // rows x qpos_dim (state before the action)
  std::vector<float> qvel;              // rows x qvel_dim
  // Optional (empty = not written): per-row reward and mask of the step taken from that row, for
  // tasks whose rewards cannot be relabelled from qpos (random penalties). OGBench has neither.
  std::vector<float> rewards;
  std::vector<float> masks;
  // Optional (empty = not written): the env the episodes come from, stored as the extra member
  // `dfc_env` (its name's bytes, uint8), which OGBench's loader never reads. LoadNpzDataset falls
  // back on it when neither the caller nor the file name names the env.
  std::string env;

  std::int64_t rows() const { return static_cast<std::int64_t>(terminals.size()); }
  // Appends one stored step; the pointers hold obs_dim / action_dim / qpos_dim / qvel_dim floats.
  void Append(const float* observation, const float* action, const float* step_qpos,
              const float* step_qvel, bool last_of_episode);
};

// Writes `raw` as OGBench does (observations, actions, qpos, qvel as float32; terminals as bool),
// compressed like np.savez_compressed; rewards / masks too when present. Fails if the columns do
// not match rows() and the dims.
Status SaveOgbenchNpz(const std::string& path, const OgbenchEpisodes& raw);

}  // namespace dfc::replay
