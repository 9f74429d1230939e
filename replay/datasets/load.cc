#include "replay/datasets/load.h"

#include <cstring>
#include <filesystem>
#include <fstream>

#include "common/tasks/task_registry.h"
#include "replay/datasets/hdf5_dataset.h"
#include "replay/datasets/npz_dataset.h"
#include "replay/snapshot.h"

namespace dfc::replay {
namespace {

namespace fs = std::filesystem;

std::string Hex(const char* bytes, std::size_t n) {
  static const char kDigits[] = "0123456789abcdef";
  std::string out;
  for (std::size_t i = 0; i < n; ++i) {
    const auto b = static_cast<unsigned char>(bytes[i]);
    out += kDigits[b >> 4];
    out += kDigits[b & 15];
    out += ' ';
  }
  return out;
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

StatusOr<Dataset> LoadDataset(const std::string& path, const std::string& env_name) {
  std::optional<tasks::TaskInfo> task;
  if (!env_name.empty()) {
    DFC_ASSIGN_OR_RETURN(auto found, tasks::FindTask(env_name));
    task = found;
  }
  const tasks::TaskInfo* task_ptr = task ? &*task : nullptr;
  std::error_code ec;
  if (!fs::exists(path, ec)) return Status::Error(path + ": no such file or directory");

  StatusOr<Dataset> loaded = Status::Error("unreachable");
  if (fs::is_directory(path, ec)) {
    loaded = LoadMinari(path);
  } else {
    char magic[8] = {};
    std::ifstream in(path, std::ios::binary);
    in.read(magic, 8);
    const std::size_t got = static_cast<std::size_t>(in.gcount());
    if (got == 8 && std::memcmp(magic, "\x89HDF\r\n\x1a\n", 8) == 0) {
      loaded = LoadHdf5Dataset(path, task_ptr);
    } else if (got >= 4 && (std::memcmp(magic, "PK\x03\x04", 4) == 0 ||
                            std::memcmp(magic, "PK\x05\x06", 4) == 0)) {
      loaded = LoadNpzDataset(path, task_ptr);
    } else if (got == 8 && std::memcmp(magic, kSnapshotMagic, 8) == 0) {
      loaded = ReadSnapshotAsDataset(path);
    } else {
      return Status::Error(path + ": not a dataset file: expected HDF5 (D4RL, Minari, generic), " +
                           "npz (OGBench, generic) or a dfc snapshot, but the file starts with " +
                           (got == 0 ? std::string("nothing (empty file)") : Hex(magic, got)));
    }
  }
  DFC_RETURN_IF_ERROR(loaded.status());
  if (task_ptr != nullptr &&
      (loaded->obs_dim != task_ptr->obs_dim || loaded->action_dim != task_ptr->action_dim)) {
    return Status::Error(path + ": observations have " + std::to_string(loaded->obs_dim) +
                         " dims and actions " + std::to_string(loaded->action_dim) + ", but env " +
                         env_name + " expects " + std::to_string(task_ptr->obs_dim) + " and " +
                         std::to_string(task_ptr->action_dim) +
                         "; is this the dataset of another env?");
  }
  return loaded;
}

Status SaveDataset(const Dataset& dataset, const std::string& path) {
  if (EndsWith(path, ".npz")) return SaveNpzDataset(dataset, path, /*compress=*/true);
  if (EndsWith(path, ".hdf5") || EndsWith(path, ".h5")) return SaveHdf5Dataset(dataset, path);
  if (EndsWith(path, ".dfcsnap")) return WriteDatasetSnapshot(dataset, path);
  return Status::Error(path + ": unknown output format; use one of " +
                       std::string(SaveExtensionsHelp()));
}

const char* SaveExtensionsHelp() {
  return ".npz (generic npz, compressed), .hdf5 / .h5 (generic HDF5), .dfcsnap (dfc snapshot)";
}

}  // namespace dfc::replay
