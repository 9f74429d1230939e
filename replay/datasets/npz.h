// NpzReader and WriteNpz: numpy .npz files, i.e. zip archives with one `<key>.npy` member per
// array, as np.savez (stored members) and np.savez_compressed (deflate) write them. The zip side is
// libzip's; the members are parsed by npy.h. Errors name the file and, for a member, the key.
//
// Call order: NpzReader::Open(path) -> keys() / Has(key) -> Read(key) as often as needed; the
// archive stays open until the reader is destroyed. WriteNpz is one call that either leaves the
// complete new file at `path` or leaves `path` as it was.
//
// Thread-safety: an NpzReader is not thread-safe (libzip's archive handle is not); use one per
// thread. WriteNpz calls on different paths may run concurrently.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "common/status.h"
#include "replay/datasets/npy.h"

struct zip;  // libzip's zip_t, kept out of this header

namespace dfc::replay {

class NpzReader {
 public:
  // Opens the archive and lists its members. Fails for a missing, empty, non-zip or truncated file.
  static StatusOr<NpzReader> Open(const std::string& path);

  NpzReader(NpzReader&&) noexcept;
  NpzReader& operator=(NpzReader&&) noexcept;
  ~NpzReader();

  const std::string& path() const { return path_; }
  // Array names in archive order: member names with ".npy" removed (members not ending in ".npy"
  // keep their whole name, and fail in Read unless they hold npy data, as in numpy).
  const std::vector<std::string>& keys() const { return keys_; }
  bool Has(const std::string& key) const;

  // Decompresses and parses one member. Errors name the file and the key: a missing key (listing
  // the keys there are), a member that fails its CRC or is cut short, a member that is not npy.
  StatusOr<NpyArray> Read(const std::string& key);

 private:
  struct ZipCloser {
    void operator()(struct zip* archive) const;
  };
  NpzReader(std::string path, std::unique_ptr<struct zip, ZipCloser> archive,
            std::vector<std::string> keys, std::vector<std::string> members);

  std::string path_;
  std::unique_ptr<struct zip, ZipCloser> archive_;
  std::vector<std::string> keys_;
  std::vector<std::string> members_;  // zip member name of keys_[i]
};

// Writes `arrays` (key, array) as an .npz at `path`: members `<key>.npy`, deflated when
// `compress` (np.savez_compressed) or stored (np.savez). Atomic (common/atomic_file.h: a temp file
// beside `path`, fsynced, renamed over it, the directory fsynced); on any failure the temporary is
// removed and `path` is untouched. Keys must be non-empty and distinct (checked).
Status WriteNpz(const std::string& path,
                const std::vector<std::pair<std::string, NpyArray>>& arrays, bool compress);

}  // namespace dfc::replay
