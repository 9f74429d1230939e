// The HDF5 loaders' shared parts (replay/datasets/hdf5_dataset.h's three layouts): the checks
// every layout makes on an array, the task-dims check, the last step of every load, and the
// layout loaders the dispatcher (LoadHdf5Dataset) picks from. Internal to replay/datasets.
// Thread-safety: as hdf5_dataset.h.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/status.h"
#include "common/tasks/task_registry.h"
#include "replay/dataset.h"
#include "replay/datasets/hdf5_dataset.h"
#include "replay/datasets/hdf5_file.h"

namespace dfc::replay::hdf5_detail {

// Observations closer than this (L2) count as the same state, as FQL's d4rl_utils decides
// episode boundaries.
constexpr double kSameObservation = 1e-6;

Status KeyError(const std::string& file, const std::string& key, const std::string& what);
// The array at `key`, every value finite.
StatusOr<Hdf5Array> ReadFinite(const Hdf5File& file, const std::string& key);
// Rank 2 (or higher with allow_higher); `expected` describes the shape for the message.
Status ExpectMatrix(const Hdf5File& file, const std::string& key, const Hdf5Array& array,
                    const char* expected, bool allow_higher = false);
// (N,) or (N, 1) -> (N,).
Status SqueezeVector(const Hdf5File& file, const std::string& key, Hdf5Array& array);
Status ExpectRows(const Hdf5File& file, const std::string& key, const Hdf5Array& array,
                  std::int64_t rows, const std::string& reference);
Status CheckTaskDims(const std::string& file, const std::string& obs_key,
                     const std::string& action_key, int obs_dim, int action_dim,
                     const tasks::TaskInfo* task);
Status RequireKeys(const Hdf5File& file, const std::vector<Hdf5Entry>& entries,
                   const std::vector<std::string>& keys, const std::string& layout);
bool Has(const std::vector<Hdf5Entry>& entries, const std::string& key);
double SquaredDistance(const float* a, const float* b, int n);
void AppendRow(std::vector<float>& out, const std::vector<float>& in, std::int64_t row, int width);
// Last checks every loader ends with: column sizes, finiteness, action clipping.
StatusOr<Dataset> Finish(Dataset d);

// Writing: a column of rows x width values, or an error naming the key.
Status CheckSize(const std::string& path, const std::string& key, const std::vector<float>& v,
                 std::int64_t rows, int width);

// The layouts (hdf5_generic.cc, d4rl_hdf5.cc, minari_hdf5.cc).
StatusOr<Dataset> LoadGeneric(const Hdf5File& file, const std::vector<Hdf5Entry>& entries,
                              const tasks::TaskInfo* task);
StatusOr<Dataset> LoadD4rl(const Hdf5File& file, const std::vector<Hdf5Entry>& entries,
                           const tasks::TaskInfo* task);
bool LooksLikeMinari(const Hdf5File& file);
StatusOr<Dataset> LoadMinariFile(const Hdf5File& file, MinariLoadInfo* info);

}  // namespace dfc::replay::hdf5_detail
