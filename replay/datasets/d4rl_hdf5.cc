#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <utility>

#include "common/atomic_file.h"
#include "replay/datasets/column_keys.h"
#include "replay/datasets/hdf5_dataset.h"
#include "replay/datasets/hdf5_internal.h"

namespace dfc::replay {
namespace hdf5_detail {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// D4RL layout.

StatusOr<Dataset> LoadD4rl(const Hdf5File& file, const std::vector<Hdf5Entry>& entries,
                           const tasks::TaskInfo* task) {
  auto key = [](ColumnId c) { return ColumnKey(DatasetFormat::kD4rl, c); };
  std::vector<std::string> required = KeysOf(DatasetFormat::kD4rl, kD4rlRequired);
  required.emplace_back(kD4rlTerminalsKey);
  DFC_RETURN_IF_ERROR(RequireKeys(file, entries, required, "D4RL (d4rl_hdf5)"));
  const char* obs_key = key(ColumnId::observations);
  DFC_ASSIGN_OR_RETURN(auto obs, ReadFinite(file, obs_key));
  DFC_RETURN_IF_ERROR(ExpectMatrix(file, obs_key, obs, DFC_COLUMN_SHAPE(obs)));
  const std::int64_t n = obs.rows();
  const int obs_dim = static_cast<int>(obs.width());
  const char* actions_key = key(ColumnId::actions);
  DFC_ASSIGN_OR_RETURN(auto actions, ReadFinite(file, actions_key));
  DFC_RETURN_IF_ERROR(ExpectMatrix(file, actions_key, actions, DFC_COLUMN_SHAPE(action)));
  DFC_RETURN_IF_ERROR(ExpectRows(file, actions_key, actions, n, obs_key));
  const int action_dim = static_cast<int>(actions.width());
  DFC_RETURN_IF_ERROR(CheckTaskDims(file.path(), obs_key, actions_key, obs_dim, action_dim, task));

  auto read_vector = [&](const std::string& vector_key) -> StatusOr<Hdf5Array> {
    DFC_ASSIGN_OR_RETURN(auto a, ReadFinite(file, vector_key));
    DFC_RETURN_IF_ERROR(SqueezeVector(file, vector_key, a));
    DFC_RETURN_IF_ERROR(ExpectRows(file, vector_key, a, n, obs_key));
    return a;
  };
  DFC_ASSIGN_OR_RETURN(auto rewards, read_vector(key(ColumnId::rewards)));
  DFC_ASSIGN_OR_RETURN(auto terminals, read_vector(kD4rlTerminalsKey));
  std::optional<Hdf5Array> timeouts;
  if (Has(entries, kD4rlTimeoutsKey)) {
    DFC_ASSIGN_OR_RETURN(auto t, read_vector(kD4rlTimeoutsKey));
    timeouts = std::move(t);
  }
  std::optional<Hdf5Array> qpos, qvel;
  for (const ColumnId column : {ColumnId::qpos, ColumnId::qvel}) {
    const char* state_key = key(column);  // infos/qpos, infos/qvel
    if (!Has(entries, state_key)) continue;
    DFC_ASSIGN_OR_RETURN(auto a, ReadFinite(file, state_key));
    DFC_RETURN_IF_ERROR(ExpectMatrix(file, state_key, a, "(N, dim)"));
    DFC_RETURN_IF_ERROR(ExpectRows(file, state_key, a, n, obs_key));
    (column == ColumnId::qpos ? qpos : qvel) = std::move(a);
  }
  // Other infos/* and metadata/* (policy weights, strings) are not transitions: left unread.

  const bool antmaze =
      task != nullptr
          ? task->family == tasks::Family::kD4rlAntmaze
          : fs::path(file.path()).filename().string().find("antmaze") != std::string::npos;
  // Without `timeouts`, qlearning_dataset counts steps against the env's limit; with no task we
  // know no limit and treat the file as having no time-limit ends.
  const int step_limit = task != nullptr ? task->max_episode_steps : 0;

  // d4rl.qlearning_dataset(terminate_on_end=False): rows i = 0..N-2, next obs = row i+1, a row
  // that is the final step of an episode by time limit is skipped (its successor row is the next
  // episode's reset). Reproduced with its quirk: after a terminal the counter restarts at 1, not
  // 0, because the kept row still increments it.
  std::vector<std::int64_t> kept;
  kept.reserve(std::max<std::int64_t>(0, n - 1));
  int episode_step = 0;
  for (std::int64_t i = 0; i + 1 < n; ++i) {
    const bool terminal = terminals.values[i] != 0.0f;
    const bool final_step =
        timeouts ? timeouts->values[i] != 0.0f : step_limit > 0 && episode_step == step_limit - 1;
    if (final_step) {
      episode_step = 0;
      continue;
    }
    if (terminal) episode_step = 0;
    kept.push_back(i);
    ++episode_step;
  }

  Dataset d;
  d.source = file.path();
  d.format = "d4rl_hdf5";
  d.obs_dim = obs_dim;
  d.action_dim = action_dim;
  d.qpos_dim = qpos ? static_cast<int>(qpos->width()) : 0;
  d.qvel_dim = qvel ? static_cast<int>(qvel->width()) : 0;
  const std::size_t m = kept.size();
  d.observations.reserve(m * obs_dim);
  d.next_observations.reserve(m * obs_dim);
  d.actions.reserve(m * action_dim);
  d.rewards.reserve(m);
  d.masks.reserve(m);
  d.terminals.reserve(m);
  for (std::size_t p = 0; p < m; ++p) {
    const std::int64_t i = kept[p];
    AppendRow(d.observations, obs.values, i, obs_dim);
    AppendRow(d.next_observations, obs.values, i + 1, obs_dim);
    AppendRow(d.actions, actions.values, i, action_dim);
    if (qpos) AppendRow(d.qpos, qpos->values, i, d.qpos_dim);
    if (qvel) AppendRow(d.qvel, qvel->values, i, d.qvel_dim);
    const bool terminal = terminals.values[i] != 0.0f;
    // FQL: antmaze rewards are shifted to -1 per step / 0 at the goal.
    d.rewards.push_back(antmaze ? rewards.values[i] - 1.0f : rewards.values[i]);
    d.masks.push_back(terminal ? 0.0f : 1.0f);
    // Boundary: the next kept row does not start at this transition's next observation (a
    // skipped timeout row or a reset after a terminal); the last kept transition always ends an
    // episode. Antmaze terminals mark goal hits that do not end the episode in the data, so
    // there only the mismatch counts; elsewhere a terminal also ends the episode.
    bool boundary = p + 1 == m;
    if (!boundary) {
      boundary = SquaredDistance(obs.values.data() + kept[p + 1] * obs_dim,
                                 obs.values.data() + (i + 1) * obs_dim,
                                 obs_dim) > kSameObservation * kSameObservation;
    }
    if (!antmaze && terminal) boundary = true;
    d.terminals.push_back(boundary ? 1.0f : 0.0f);
  }
  return Finish(std::move(d));
}

}  // namespace hdf5_detail

using namespace hdf5_detail;  // NOLINT: this file's own layout helpers
namespace fs = std::filesystem;

namespace {

// The layout itself, written in place at `path`; SaveD4rlHdf5 points it at a temp file.
Status WriteD4rlLayout(const D4rlArrays& data, const std::string& path,
                       const D4rlWriteOptions& options) {
  const std::int64_t n =
      data.obs_dim > 0 ? static_cast<std::int64_t>(data.observations.size()) / data.obs_dim : 0;
  // Keys from column_keys.h, in the order D4RL's files have them (spelled here: the raw flags sit
  // between the columns, and the file's layout follows this order).
  auto d4rl_key = [](ColumnId c) { return ColumnKey(DatasetFormat::kD4rl, c); };
  const char* obs_key = d4rl_key(ColumnId::observations);
  const char* actions_key = d4rl_key(ColumnId::actions);
  const char* rewards_key = d4rl_key(ColumnId::rewards);
  const char* qpos_key = d4rl_key(ColumnId::qpos);
  const char* qvel_key = d4rl_key(ColumnId::qvel);
  DFC_RETURN_IF_ERROR(CheckSize(path, obs_key, data.observations, n, data.obs_dim));
  DFC_RETURN_IF_ERROR(CheckSize(path, actions_key, data.actions, n, data.action_dim));
  DFC_RETURN_IF_ERROR(CheckSize(path, rewards_key, data.rewards, n, 1));
  DFC_RETURN_IF_ERROR(CheckSize(path, kD4rlTerminalsKey, data.terminals, n, 1));
  if (!data.timeouts.empty()) {
    DFC_RETURN_IF_ERROR(CheckSize(path, kD4rlTimeoutsKey, data.timeouts, n, 1));
  }
  if (data.qpos_dim > 0) {
    DFC_RETURN_IF_ERROR(CheckSize(path, qpos_key, data.qpos, n, data.qpos_dim));
  }
  if (data.qvel_dim > 0) {
    DFC_RETURN_IF_ERROR(CheckSize(path, qvel_key, data.qvel, n, data.qvel_dim));
  }
  DFC_ASSIGN_OR_RETURN(auto file, Hdf5File::Create(path));
  auto shape1 = [n](bool column) {
    return column ? std::vector<std::int64_t>{n, 1} : std::vector<std::int64_t>{n};
  };
  DFC_RETURN_IF_ERROR(file.Write(obs_key, {n, data.obs_dim}, data.observations));
  DFC_RETURN_IF_ERROR(file.Write(actions_key, {n, data.action_dim}, data.actions));
  DFC_RETURN_IF_ERROR(
      file.Write(rewards_key, shape1(options.column_rewards), data.rewards, options.rewards_type));
  DFC_RETURN_IF_ERROR(file.Write(kD4rlTerminalsKey, shape1(options.column_terminals),
                                 data.terminals, options.terminals_type));
  if (!data.timeouts.empty()) {
    DFC_RETURN_IF_ERROR(file.Write(kD4rlTimeoutsKey, {n}, data.timeouts, options.timeouts_type));
  }
  if (data.qpos_dim > 0) {
    DFC_RETURN_IF_ERROR(file.Write(qpos_key, {n, data.qpos_dim}, data.qpos));
  }
  if (data.qvel_dim > 0) {
    DFC_RETURN_IF_ERROR(file.Write(qvel_key, {n, data.qvel_dim}, data.qvel));
  }
  for (const auto& [key, values] : options.extra_infos) {
    if (n == 0 || values.size() % n != 0) {
      return KeyError(path, "infos/" + key,
                      "given " + std::to_string(values.size()) + " values, not a multiple of " +
                          std::to_string(n) + " rows");
    }
    const std::int64_t width = static_cast<std::int64_t>(values.size()) / n;
    DFC_RETURN_IF_ERROR(file.Write("infos/" + key, {n, width}, values));
  }
  for (const auto& [key, text] : options.metadata_strings) {
    DFC_RETURN_IF_ERROR(file.WriteString("metadata/" + key, text));
  }
  return file.Close();
}

}  // namespace

Status SaveD4rlHdf5(const D4rlArrays& data, const std::string& path,
                    const D4rlWriteOptions& options) {
  DFC_ASSIGN_OR_RETURN(AtomicFile out, AtomicFile::Begin(path));
  // HDF5 creates and closes the temp file itself; on an error ~AtomicFile removes it.
  DFC_RETURN_IF_ERROR_CTX(WriteD4rlLayout(data, out.path_for_writing(), options),
                          "writing " + path);
  return out.Commit();
}

}  // namespace dfc::replay
