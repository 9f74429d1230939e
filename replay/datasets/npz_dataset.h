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
//     episode), qpos, qvel, and for OGBench's scene / puzzle button_states (N, buttons). Loaded
//     with ogbench.utils.load_dataset's regular-mode semantics (docs/datasets.md, "Format
//     conventions"): rows with terminals = 1
//     are dropped, the next observation is the following row, terminals = 1 on each trajectory's
//     last transition, qpos / qvel of the kept rows (the state before the action). Singletask
//     relabelling from the task's success rule on the current row's qpos: rewards = success - 1,
//     masks = 1 - success; OGBench's manipulation tasks (cube, scene, puzzle): rewards =
//     satisfied subtasks - subtasks, masks = 1 - all satisfied, from qpos and, for scene and
//     puzzle, `button_states` (which a labelled file, such as an evaluation's trajectories, may
//     lack: then its stored rewards and masks are used).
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

#include "common/episodes.h"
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

// The raw OGBench layout (common/episodes.h, where collectors and rollouts make it without any
// storage); SaveOgbenchNpz writes it as OGBench's generators do.
using OgbenchEpisodes = ::dfc::OgbenchEpisodes;

// Writes `raw` as OGBench does (observations, actions, qpos, qvel as float32; terminals as bool;
// button_states, when raw.buttons > 0, as (N, buttons) int64), compressed like
// np.savez_compressed; rewards / masks too when present. Fails if the columns do not match rows()
// and the dims.
Status SaveOgbenchNpz(const std::string& path, const OgbenchEpisodes& raw);

}  // namespace dfc::replay
