// Collected episodes in memory: the per-step rows that data collectors (actor/experts/) and
// rollouts (actor/rollout.h) return, and that replay's writers store (deploy/ calls them). They
// live here, below both, so that the environments and experts know no storage format: dfc_actor
// links dfc_common only (docs/architecture.md, "Layers and library targets").
//
// Thread-safety: plain values; one writer at a time.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace dfc {

// The raw OGBench layout, row per stored environment step: episodes one after another, each
// ending with a row whose terminal is set (that row's observation has no successor). Collectors
// and rollouts Append steps; replay::SaveOgbenchNpz (replay/datasets/npz_dataset.h) writes them as
// OGBench's generators do.
struct OgbenchEpisodes {
  int obs_dim = 0;
  int action_dim = 0;
  int qpos_dim = 0;
  int qvel_dim = 0;
  int buttons = 0;                      // OGBench's scene (2) and puzzle (rows x cols); 0 elsewhere
  std::vector<float> observations;      // rows x obs_dim
  std::vector<float> actions;           // rows x action_dim
  std::vector<std::uint8_t> terminals;  // rows; 1 on the last stored step of each episode
  std::vector<float> qpos;              // rows x qpos_dim (state before the action)
  std::vector<float> qvel;              // rows x qvel_dim
  // rows x buttons, empty = not written: each button's on / off state (0 / 1) before the action,
  // OGBench's `button_states` (stored as int64, like its generator), which the manipulation
  // relabel reads beside qpos. Filled by AppendButtonStates after each Append.
  std::vector<std::int64_t> button_states;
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
  // Appends the button states of the row just appended: `buttons` values, each 0 or 1.
  void AppendButtonStates(const int* states);
};

// The raw per-step arrays of a D4RL file (N rows each, row-major), as the D4RL ant collector makes
// them; replay::SaveD4rlHdf5 (replay/datasets/hdf5_dataset.h) writes them.
struct D4rlArrays {
  int obs_dim = 0;
  int action_dim = 0;
  int qpos_dim = 0;                 // 0 = no infos/qpos
  int qvel_dim = 0;                 // 0 = no infos/qvel
  std::vector<float> observations;  // N x obs_dim
  std::vector<float> actions;       // N x action_dim
  std::vector<float> rewards;       // N
  std::vector<float> terminals;     // N, 0 / 1
  std::vector<float> timeouts;      // N, 0 / 1; empty = no `timeouts` key
  std::vector<float> qpos;          // N x qpos_dim
  std::vector<float> qvel;          // N x qvel_dim
};

}  // namespace dfc
