// HDF5 dataset loaders and writers: D4RL files, Minari datasets and dfc's generic HDF5 layout
// (the dict FQL's pipeline produces), all turned into a replay::Dataset with the conventions of
// docs/datasets.md, "Format conventions":
//
//   generic   ("hdf5"):      observations, actions, rewards, next_observations, masks and/or
//                            terminals [, qpos, qvel] at the root; loaded as stored.
//   D4RL      ("d4rl_hdf5"): observations, actions, rewards, terminals [, timeouts, infos/qpos,
//                            infos/qvel, infos/..., metadata/...]; qlearning_dataset semantics plus
//                            FQL's per-family reward / mask / boundary conventions.
//   Minari    ("minari"):    data/main_data.hdf5 with groups episode_<k> (+ data/metadata.json).
//
// Every loader checks shapes, ranks, finiteness and (given a task) the env's dims, names the file
// and the key in each error, never fixes data silently, and clips actions (Dataset::ClipActions).
// The writers produce the same layouts, for test fixtures and for users who want those formats.
//
// Call order: none; each function opens, reads or writes, and closes its files.
// Thread-safety: the functions share no state; concurrent calls serialise inside the HDF5 wrapper
// (replay/datasets/hdf5_file.h). Concurrent writers to one path are not coordinated.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "common/episodes.h"
#include "common/status.h"
#include "common/tasks/task_registry.h"
#include "replay/dataset.h"
#include "replay/datasets/hdf5_file.h"

namespace dfc::replay {

// What a Minari load noticed besides the transitions, so nothing it tolerated goes unreported.
struct MinariLoadInfo {
  std::int64_t episodes = 0;
  std::int64_t steps = 0;  // sum of the episodes' T (actions rows), before any drop
  // Episodes stored with T observations instead of T+1 (Minari #199): their last transition has
  // no next observation and was dropped, one per such episode.
  std::int64_t short_episodes = 0;
  bool had_metadata_json = false;
};

// Loads an HDF5 file, detecting the layout from its content: episode_<k> groups at the root ->
// Minari (as LoadMinari on that file); next_observations and rewards -> generic; otherwise D4RL.
// `task` (may be null) is checked against the file's obs / action dims and picks the D4RL
// convention (antmaze when task->family is kD4rlAntmaze; with no task, when the file name contains
// "antmaze") and the step-counting time limit for D4RL files without `timeouts`.
// `minari_info` (may be null) is filled when the file is a Minari one.
StatusOr<Dataset> LoadHdf5Dataset(const std::string& path, const tasks::TaskInfo* task,
                                  MinariLoadInfo* minari_info = nullptr);

// Loads a Minari HDF5 dataset. `path` is the dataset directory, its data/ folder or
// data/main_data.hdf5. data/metadata.json, when present, must agree with the file on
// total_episodes / total_steps and declare Box observation and action spaces.
StatusOr<Dataset> LoadMinari(const std::string& path, MinariLoadInfo* info = nullptr);

// Writes `d` in the generic layout so that LoadHdf5Dataset(path, nullptr) returns it unchanged
// (format "hdf5", source = path). Atomic (common/atomic_file.h): written to a temp file beside
// `path`, closed, fsynced and renamed over it; the temporary is removed on failure.
Status SaveHdf5Dataset(const Dataset& d, const std::string& path);

// The raw per-step arrays of a D4RL file (common/episodes.h, where the D4RL ant collector makes
// them without any storage).
using D4rlArrays = ::dfc::D4rlArrays;

// The storage quirks real D4RL files have, so fixtures can reproduce each one.
struct D4rlWriteOptions {
  Hdf5StoredType rewards_type = Hdf5StoredType::kFloat32;  // kFloat64: the antmaze relabel quirk
  Hdf5StoredType terminals_type = Hdf5StoredType::kBool;   // kFloat32: 0/1 float terminals
  Hdf5StoredType timeouts_type = Hdf5StoredType::kBool;
  bool column_rewards = false;    // store rewards as (N, 1)
  bool column_terminals = false;  // store terminals as (N, 1)
  // Scalar strings under metadata/, key relative to metadata/ ("algorithm", "policy/nonlinearity").
  std::map<std::string, std::string> metadata_strings;
  // Extra float arrays under infos/, key relative to infos/ ("goal"); each N x (size / N).
  std::map<std::string, std::vector<float>> extra_infos;
};

// Writes the raw D4RL layout, atomically (common/atomic_file.h).
Status SaveD4rlHdf5(const D4rlArrays& data, const std::string& path,
                    const D4rlWriteOptions& options = {});

// One Minari episode of T steps.
struct MinariEpisode {
  std::vector<float> observations;  // (T+1) x obs_dim; T x obs_dim reproduces the short quirk
  std::vector<float> actions;       // T x action_dim
  std::vector<float> rewards;       // T
  std::vector<float> terminations;  // T, 0 / 1 (stored as bool)
  std::vector<float> truncations;   // T, 0 / 1 (stored as bool)
};

struct MinariArrays {
  std::string dataset_id = "dfc/export-v0";
  int obs_dim = 0;
  int action_dim = 0;
  std::vector<MinariEpisode> episodes;  // written as episode_0, episode_1, ...
};

// Writes `directory`/data/main_data.hdf5 and `directory`/data/metadata.json (Box spaces,
// total_episodes, total_steps), creating the folders.
Status SaveMinari(const MinariArrays& data, const std::string& directory);

}  // namespace dfc::replay
