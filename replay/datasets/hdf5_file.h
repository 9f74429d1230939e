// Hdf5File: the one place dfc talks to the HDF5 C API. It owns an open file handle (RAII) and
// offers what the dataset loaders and writers need and nothing more: list every dataset under a
// group (recursively, with shape and element kind), read any numeric or boolean dataset as float32
// with its shape, and write float32 / float64 / bool / int64 arrays, scalar strings and integer
// attributes in the layouts h5py produces. Every failure becomes a Status whose message names the
// file and the key; HDF5's own automatic error printing to stderr is switched off, and the most
// specific entry of its error stack is folded into our message instead.
//
// Call order: OpenReadOnly() or Create(), then any reads / writes, then Close() (for a written
// file, Close() is where buffered data reach the disk, so check its Status; the destructor closes
// too but cannot report).
//
// Thread-safety: Debian's libhdf5 is built without --enable-threadsafe, so every call here takes
// one process-wide lock; different Hdf5File objects may be used from different threads (their
// calls serialise). One object must not be moved or closed while another thread uses it.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/status.h"

namespace dfc::replay {

// What the elements of a stored dataset are, as far as the loaders care.
enum class Hdf5Kind {
  kFloat,    // H5T_FLOAT of any size
  kInteger,  // H5T_INTEGER of any size / sign
  kBool,     // an ENUM over an integer (h5py's numpy bool: {FALSE=0, TRUE=1}) or a BITFIELD
  kString,   // fixed or variable length strings: skipped by the loaders (D4RL metadata/...)
  kOther,    // compound, opaque, reference, ...: not readable as numbers
};

const char* Hdf5KindName(Hdf5Kind kind);

// One dataset found by ListDatasets().
struct Hdf5Entry {
  std::string path;                 // relative to the file root, no leading '/': "infos/qpos"
  std::vector<std::int64_t> shape;  // empty for a scalar
  Hdf5Kind kind = Hdf5Kind::kOther;
};

// A dataset read as float32, row-major.
struct Hdf5Array {
  std::vector<std::int64_t> shape;  // empty for a scalar
  std::vector<float> values;

  // First dimension (1 for a scalar).
  std::int64_t rows() const { return shape.empty() ? 1 : shape[0]; }
  // Product of the trailing dimensions (1 for rank 0 and 1).
  std::int64_t width() const;
};

// How Write() stores the float values it is given.
enum class Hdf5StoredType {
  kFloat32,
  kFloat64,
  kBool,  // nonzero -> TRUE, as an h5py-compatible ENUM over int8 {FALSE=0, TRUE=1}
  kInt64,
};

class Hdf5File {
 public:
  // Opens an existing file read-only. Errors distinguish a missing file, a file that is not HDF5
  // (no signature) and an HDF5 file that the library cannot open (truncated or corrupt).
  static StatusOr<Hdf5File> OpenReadOnly(const std::string& path);
  // Creates (truncates) a file for writing.
  static StatusOr<Hdf5File> Create(const std::string& path);

  Hdf5File(Hdf5File&& other) noexcept;
  Hdf5File& operator=(Hdf5File&& other) noexcept;
  Hdf5File(const Hdf5File&) = delete;
  Hdf5File& operator=(const Hdf5File&) = delete;
  ~Hdf5File();

  const std::string& path() const { return path_; }

  // Every dataset under `group` ("" or "/" = the root), recursively, sorted by path. Soft and
  // external links are not followed (an external link could point anywhere).
  StatusOr<std::vector<Hdf5Entry>> ListDatasets(const std::string& group = "") const;
  // Names of the groups directly inside `group` (not recursive), in storage order.
  StatusOr<std::vector<std::string>> ListGroups(const std::string& group = "") const;

  bool HasDataset(const std::string& path) const;
  bool HasGroup(const std::string& path) const;

  // Shape and kind of one dataset, without reading it.
  StatusOr<Hdf5Entry> Describe(const std::string& path) const;

  // Reads a numeric or boolean dataset as float32. Integers convert exactly up to 2^24; float64
  // values outside the float32 range are an error (not a silent Inf); enum values are their
  // integer codes (so h5py bools read as 0 / 1). Strings and other kinds are an error that names
  // the key and the kind found.
  StatusOr<Hdf5Array> ReadFloat(const std::string& path) const;

  // An integer attribute of the object at `object_path`, or nullopt when it has none of that name.
  StatusOr<std::optional<std::int64_t>> ReadIntAttribute(const std::string& object_path,
                                                         const std::string& name) const;

  // Writes a new dataset (intermediate groups are created). values.size() must equal the product
  // of `shape` (empty shape = scalar).
  Status Write(const std::string& path, const std::vector<std::int64_t>& shape,
               const std::vector<float>& values, Hdf5StoredType type = Hdf5StoredType::kFloat32);
  // Writes a scalar variable-length UTF-8 string, as h5py does for `f[key] = "text"`.
  Status WriteString(const std::string& path, const std::string& value);
  // Creates a group (and its parents); no error when it exists.
  Status CreateGroup(const std::string& path);
  // Writes (or overwrites) a scalar int64 attribute on an existing group or dataset.
  Status WriteIntAttribute(const std::string& object_path, const std::string& name,
                           std::int64_t value);

  // Flushes and closes. Safe to call twice; later calls on this object fail.
  Status Close();

 private:
  Hdf5File(std::string path, std::int64_t id, bool writable)
      : path_(std::move(path)), id_(id), writable_(writable) {}

  // "<file>: key '<key>': <what>".
  Status KeyError(const std::string& key, const std::string& what) const;
  Status CheckOpen(const std::string& key) const;
  Status CheckWritable(const std::string& key) const;

  std::string path_;
  std::int64_t id_ = -1;  // the hid_t; int64_t so this header does not need <hdf5.h>
  bool writable_ = false;
};

}  // namespace dfc::replay
