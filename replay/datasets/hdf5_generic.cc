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

// Reads column `c` of a generic file under its key (column_keys.h), when the file has it, into
// `out`: (N, width) for the columns of a width other than one, else squeezed to (N,); every
// column after observations must have its rows.
Status ReadGenericColumn(const Hdf5File& file, const std::vector<Hdf5Entry>& entries, ColumnId c,
                         bool matrix, const char* expected_shape,
                         std::optional<Hdf5Array> (&out)[kNumStoredColumns]) {
  const char* key = ColumnKey(DatasetFormat::kGeneric, c);
  if (!Has(entries, key)) return Status::Ok();
  DFC_ASSIGN_OR_RETURN(auto a, ReadFinite(file, key));
  if (matrix) {
    DFC_RETURN_IF_ERROR(ExpectMatrix(file, key, a, expected_shape));
  } else {
    DFC_RETURN_IF_ERROR(SqueezeVector(file, key, a));
  }
  if (c != ColumnId::observations) {
    DFC_RETURN_IF_ERROR(
        ExpectRows(file, key, a, out[Index(ColumnId::observations)]->rows(), "observations"));
  }
  out[Index(c)] = std::move(a);
  return Status::Ok();
}

StatusOr<Dataset> LoadGeneric(const Hdf5File& file, const std::vector<Hdf5Entry>& entries,
                              const tasks::TaskInfo* task) {
  DFC_RETURN_IF_ERROR(RequireKeys(file, entries, KeysOf(DatasetFormat::kGeneric, kGenericRequired),
                                  "generic HDF5 (hdf5)"));
  const bool has_masks = Has(entries, ColumnKey(DatasetFormat::kGeneric, ColumnId::masks));
  const bool has_terminals = Has(entries, ColumnKey(DatasetFormat::kGeneric, ColumnId::terminals));
  if (!has_masks && !has_terminals) {
    return KeyError(file.path(), "masks",
                    "is missing and so is 'terminals'; a generic HDF5 file needs at least one "
                    "of them");
  }
  // Every stored column the file has, in the list's order (observations first, so the others'
  // rows check against it).
  std::optional<Hdf5Array> columns[kNumStoredColumns];
#define DFC_READ_HDF5_COLUMN(name, width)                                                        \
  DFC_RETURN_IF_ERROR(ReadGenericColumn(file, entries, ColumnId::name, !DFC_ROW_IS_VALUE(width), \
                                        DFC_COLUMN_SHAPE(width), columns));
  DFC_STORED_COLUMNS(DFC_READ_HDF5_COLUMN)
#undef DFC_READ_HDF5_COLUMN
  const Hdf5Array& obs = *columns[Index(ColumnId::observations)];
  const Hdf5Array& next = *columns[Index(ColumnId::next_observations)];
  const std::int64_t n = obs.rows();
  if (next.width() != obs.width()) {
    return KeyError(file.path(), "next_observations",
                    "has width " + std::to_string(next.width()) + " but 'observations' has " +
                        std::to_string(obs.width()));
  }

  Dataset d;
  d.source = file.path();
  d.format = "hdf5";
  d.obs_dim = static_cast<int>(obs.width());
  d.action_dim = static_cast<int>(columns[Index(ColumnId::actions)]->width());
  if (const auto& qpos = columns[Index(ColumnId::qpos)])
    d.qpos_dim = static_cast<int>(qpos->width());
  if (const auto& qvel = columns[Index(ColumnId::qvel)])
    d.qvel_dim = static_cast<int>(qvel->width());
  DFC_RETURN_IF_ERROR(
      CheckTaskDims(file.path(), "observations", "actions", d.obs_dim, d.action_dim, task));
#define DFC_TAKE_HDF5_COLUMN(name, width) \
  if (auto& c = columns[Index(ColumnId::name)]) d.name = std::move(c->values);
  DFC_STORED_COLUMNS(DFC_TAKE_HDF5_COLUMN)
#undef DFC_TAKE_HDF5_COLUMN

  // Derived columns: rules, not stored data.
  if (!has_masks) {
    d.masks.resize(n);
    for (std::int64_t i = 0; i < n; ++i) d.masks[i] = 1.0f - d.terminals[i];
  }
  if (!has_terminals) {
    // Boundary where the next row does not continue this transition; the last row always ends.
    d.terminals.resize(n);
    for (std::int64_t i = 0; i < n; ++i) {
      const bool last = i + 1 == n;
      d.terminals[i] = last || SquaredDistance(d.observations.data() + (i + 1) * d.obs_dim,
                                               d.next_observations.data() + i * d.obs_dim,
                                               d.obs_dim) > kSameObservation * kSameObservation;
    }
  }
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
