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
#include "common/column_row.h"
#include "common/columns.h"
#include "replay/datasets/column_keys.h"
#include "replay/datasets/hdf5_dataset.h"
#include "replay/datasets/hdf5_internal.h"

namespace dfc::replay {
namespace hdf5_detail {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// Generic layout.

StatusOr<Dataset> LoadGeneric(const Hdf5File& file, const std::vector<Hdf5Entry>& entries,
                              const tasks::TaskInfo* task) {
  DFC_RETURN_IF_ERROR(RequireKeys(file, entries,
                                  {"observations", "actions", "rewards", "next_observations"},
                                  "generic HDF5 (hdf5)"));
  const bool has_masks = Has(entries, "masks");
  const bool has_terminals = Has(entries, "terminals");
  if (!has_masks && !has_terminals) {
    return KeyError(file.path(), "masks",
                    "is missing and so is 'terminals'; a generic HDF5 file needs at least one "
                    "of them");
  }
  DFC_ASSIGN_OR_RETURN(auto obs, ReadFinite(file, "observations"));
  DFC_RETURN_IF_ERROR(ExpectMatrix(file, "observations", obs, "(N, obs_dim)"));
  const std::int64_t n = obs.rows();
  StatusOr<Hdf5Array> actions = ReadFinite(file, "actions");
  if (!actions.ok()) return actions.status();
  DFC_RETURN_IF_ERROR(ExpectMatrix(file, "actions", *actions, "(N, action_dim)"));
  DFC_RETURN_IF_ERROR(ExpectRows(file, "actions", *actions, n, "observations"));
  DFC_ASSIGN_OR_RETURN(auto next, ReadFinite(file, "next_observations"));
  DFC_RETURN_IF_ERROR(ExpectMatrix(file, "next_observations", next, "(N, obs_dim)"));
  DFC_RETURN_IF_ERROR(ExpectRows(file, "next_observations", next, n, "observations"));
  if (next.width() != obs.width()) {
    return KeyError(file.path(), "next_observations",
                    "has width " + std::to_string(next.width()) + " but 'observations' has " +
                        std::to_string(obs.width()));
  }

  Dataset d;
  d.source = file.path();
  d.format = "hdf5";
  d.obs_dim = static_cast<int>(obs.width());
  d.action_dim = static_cast<int>(actions->width());
  DFC_RETURN_IF_ERROR(
      CheckTaskDims(file.path(), "observations", "actions", d.obs_dim, d.action_dim, task));

  auto read_vector = [&](const std::string& key) -> StatusOr<std::vector<float>> {
    DFC_ASSIGN_OR_RETURN(auto a, ReadFinite(file, key));
    DFC_RETURN_IF_ERROR(SqueezeVector(file, key, a));
    DFC_RETURN_IF_ERROR(ExpectRows(file, key, a, n, "observations"));
    return std::move(a.values);
  };
  StatusOr<std::vector<float>> rewards = read_vector("rewards");
  if (!rewards.ok()) return rewards.status();
  d.rewards = std::move(rewards).value();
  if (has_terminals) {
    DFC_ASSIGN_OR_RETURN(auto t, read_vector("terminals"));
    d.terminals = std::move(t);
  }
  if (has_masks) {
    DFC_ASSIGN_OR_RETURN(auto m, read_vector("masks"));
    d.masks = std::move(m);
  } else {
    d.masks.resize(n);
    for (std::int64_t i = 0; i < n; ++i) d.masks[i] = 1.0f - d.terminals[i];
  }
  if (!has_terminals) {
    // Boundary where the next row does not continue this transition; the last row always ends.
    d.terminals.resize(n);
    for (std::int64_t i = 0; i < n; ++i) {
      const bool last = i + 1 == n;
      d.terminals[i] = last || SquaredDistance(obs.values.data() + (i + 1) * d.obs_dim,
                                               next.values.data() + i * d.obs_dim,
                                               d.obs_dim) > kSameObservation * kSameObservation;
    }
  }
  for (const ColumnId column : {ColumnId::qpos, ColumnId::qvel}) {
    const char* key = ColumnKey(DatasetFormat::kGeneric, column);
    if (!Has(entries, key)) continue;
    DFC_ASSIGN_OR_RETURN(auto a, ReadFinite(file, key));
    DFC_RETURN_IF_ERROR(ExpectMatrix(file, key, a, "(N, dim)"));
    DFC_RETURN_IF_ERROR(ExpectRows(file, key, a, n, "observations"));
    if (column == ColumnId::qpos) {
      d.qpos_dim = static_cast<int>(a.width());
      d.qpos = std::move(a.values);
    } else {
      d.qvel_dim = static_cast<int>(a.width());
      d.qvel = std::move(a.values);
    }
  }
  d.observations = std::move(obs.values);
  d.actions = std::move(actions->values);
  d.next_observations = std::move(next.values);
  return Finish(std::move(d));
}

Status WriteGenericFile(const Dataset& d, const std::string& path) {
  const std::int64_t n = d.size();
  DFC_ASSIGN_OR_RETURN(auto file, Hdf5File::Create(path));
  // Every stored column under its generic key (column_keys.h), in the list's order; width-one
  // columns as vectors (N), the others (N, width); columns of width 0 are absent.
  const ColumnDims dims = d.Dims();
#define DFC_WRITE_COLUMN(name, width)                                                             \
  if (dims.width > 0) {                                                                           \
    const auto w = static_cast<std::int64_t>(dims.width);                                         \
    DFC_RETURN_IF_ERROR(file.Write(                                                               \
        ColumnKey(DatasetFormat::kGeneric, ColumnId::name),                                       \
        DFC_ROW_IS_VALUE(width) ? std::vector<std::int64_t>{n} : std::vector<std::int64_t>{n, w}, \
        d.name));                                                                                 \
  }
  DFC_STORED_COLUMNS(DFC_WRITE_COLUMN)
#undef DFC_WRITE_COLUMN
  return file.Close();
}

}  // namespace hdf5_detail

using namespace hdf5_detail;  // NOLINT: this file's own layout helpers

Status SaveHdf5Dataset(const Dataset& d, const std::string& path) {
  const std::int64_t n = d.size();
  const ColumnDims dims = d.Dims();
#define DFC_CHECK_COLUMN_SIZE(name, width)                                                         \
  if (dims.width > 0) {                                                                            \
    DFC_RETURN_IF_ERROR(CheckSize(path, #name, d.name, n, static_cast<std::int64_t>(dims.width))); \
  }
  DFC_STORED_COLUMNS(DFC_CHECK_COLUMN_SIZE)
#undef DFC_CHECK_COLUMN_SIZE

  DFC_ASSIGN_OR_RETURN(AtomicFile out, AtomicFile::Begin(path));
  // HDF5 creates and closes the temp file itself; on error ~AtomicFile removes it.
  DFC_RETURN_IF_ERROR_CTX(WriteGenericFile(d, out.path_for_writing()), "writing " + path);
  return out.Commit();
}

}  // namespace dfc::replay
