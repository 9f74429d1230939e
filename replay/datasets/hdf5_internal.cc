#include "replay/datasets/hdf5_internal.h"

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

#include "replay/datasets/hdf5_internal.h"
#include "replay/datasets/shape_string.h"

namespace dfc::replay {
namespace hdf5_detail {

namespace fs = std::filesystem;

Status KeyError(const std::string& file, const std::string& key, const std::string& what) {
  return Status::Error(file + ": key '" + key + "': " + what);
}

// Reads `key` as float32 and rejects NaN / Inf here, where the message can still name the stored
// key and row (after the D4RL reshuffle a bad last observation would surface as
// 'next_observations').
StatusOr<Hdf5Array> ReadFinite(const Hdf5File& file, const std::string& key) {
  DFC_ASSIGN_OR_RETURN(auto array, file.ReadFloat(key));
  const std::int64_t width = std::max<std::int64_t>(1, array.width());
  for (std::size_t i = 0; i < array.values.size(); ++i) {
    if (!std::isfinite(array.values[i])) {
      std::ostringstream msg;
      msg << "non-finite value (" << array.values[i] << ") at row " << i / width
          << "; expected finite numbers (fix or drop those rows)";
      return KeyError(file.path(), key, msg.str());
    }
  }
  return array;
}

// A per-row matrix: rank 2 (N, width), or with `allow_higher` any rank >= 1, flattened per row.
Status ExpectMatrix(const Hdf5File& file, const std::string& key, const Hdf5Array& array,
                    const char* expected, bool allow_higher) {
  const std::size_t rank = array.shape.size();
  const bool rank_ok = allow_higher ? rank >= 1 : rank == 2;
  if (!rank_ok) {
    return KeyError(file.path(), key,
                    "has shape " + ShapeString(array.shape) + ", expected " + expected);
  }
  if (rank >= 2 && array.width() <= 0) {
    return KeyError(
        file.path(), key,
        "has shape " + ShapeString(array.shape) + " (zero width), expected " + expected);
  }
  return Status::Ok();
}

// A per-row scalar: (N,), or (N, 1) which is squeezed to (N,) as D4RL's loader does.
Status SqueezeVector(const Hdf5File& file, const std::string& key, Hdf5Array& array) {
  if (array.shape.size() == 2 && array.shape[1] == 1) array.shape.pop_back();
  if (array.shape.size() != 1) {
    return KeyError(file.path(), key,
                    "has shape " + ShapeString(array.shape) + ", expected (N,) or (N, 1)");
  }
  return Status::Ok();
}

Status ExpectRows(const Hdf5File& file, const std::string& key, const Hdf5Array& array,
                  std::int64_t rows, const std::string& reference) {
  if (array.rows() != rows) {
    return KeyError(file.path(), key,
                    "has " + std::to_string(array.rows()) + " rows but '" + reference + "' has " +
                        std::to_string(rows) +
                        "; every per-step array needs the same first "
                        "dimension (ragged file)");
  }
  return Status::Ok();
}

Status CheckTaskDims(const std::string& file, const std::string& obs_key,
                     const std::string& action_key, int obs_dim, int action_dim,
                     const tasks::TaskInfo* task) {
  if (task == nullptr) return Status::Ok();
  if (task->obs_dim > 0 && obs_dim != task->obs_dim) {
    return KeyError(file, obs_key,
                    "has observation width " + std::to_string(obs_dim) + " but env '" + task->name +
                        "' expects obs_dim " + std::to_string(task->obs_dim) +
                        " (wrong file for this env?)");
  }
  if (task->action_dim > 0 && action_dim != task->action_dim) {
    return KeyError(file, action_key,
                    "has action width " + std::to_string(action_dim) + " but env '" + task->name +
                        "' expects action_dim " + std::to_string(task->action_dim) +
                        " (wrong file for this env?)");
  }
  return Status::Ok();
}

// The keys that must exist, with one error naming all that are missing and what the file has.
Status RequireKeys(const Hdf5File& file, const std::vector<Hdf5Entry>& entries,
                   const std::vector<std::string>& keys, const std::string& layout) {
  std::set<std::string> present;
  for (const Hdf5Entry& e : entries) present.insert(e.path);
  for (const std::string& key : keys) {
    if (present.count(key)) continue;
    std::string found;
    for (const Hdf5Entry& e : entries) found += (found.empty() ? "" : ", ") + e.path;
    std::string needed;
    for (const std::string& k : keys) needed += (needed.empty() ? "" : ", ") + k;
    return KeyError(file.path(), key,
                    "is missing; a " + layout + " file needs " + needed +
                        " (found: " + (found.empty() ? "no datasets" : found) + ")");
  }
  return Status::Ok();
}

bool Has(const std::vector<Hdf5Entry>& entries, const std::string& key) {
  return std::any_of(entries.begin(), entries.end(),
                     [&](const Hdf5Entry& e) { return e.path == key; });
}

double SquaredDistance(const float* a, const float* b, int n) {
  double s = 0;
  for (int i = 0; i < n; ++i) {
    const double d = static_cast<double>(a[i]) - b[i];
    s += d * d;
  }
  return s;
}

void AppendRow(std::vector<float>& out, const std::vector<float>& in, std::int64_t row, int width) {
  out.insert(out.end(), in.begin() + row * width, in.begin() + (row + 1) * width);
}

// Last checks every loader ends with: column sizes, finiteness, action clipping.
StatusOr<Dataset> Finish(Dataset d) {
  DFC_RETURN_IF_ERROR(d.Validate());
  d.ClipActions();
  return d;
}

Status CheckSize(const std::string& path, const std::string& key, const std::vector<float>& v,
                 std::int64_t rows, int width) {
  if (static_cast<std::int64_t>(v.size()) != rows * width) {
    return KeyError(path, key,
                    "given " + std::to_string(v.size()) + " values, expected " +
                        std::to_string(rows) + " x " + std::to_string(width));
  }
  return Status::Ok();
}

}  // namespace hdf5_detail
}  // namespace dfc::replay
