#include "replay/datasets/npz.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zip.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <set>

#include "common/atomic_file.h"

namespace dfc::replay {
namespace {

std::string ZipErrorString(int code) {
  zip_error_t error;
  zip_error_init_with_code(&error, code);
  std::string message = zip_error_strerror(&error);
  zip_error_fini(&error);
  return message;
}

std::string Errno() { return std::strerror(errno); }

// Writes the archive to `tmp`; the caller commits it.
Status WriteArchive(const std::string& path, const std::string& tmp,
                    const std::vector<std::pair<std::string, NpyArray>>& arrays, bool compress) {
  int code = 0;
  zip_t* archive = zip_open(tmp.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &code);
  if (archive == nullptr) {
    return Status::Error("writing " + path + ": cannot create " + tmp + ": " +
                         ZipErrorString(code));
  }
  // libzip reads the member buffers only in zip_close, so they must outlive the loop.
  std::vector<std::vector<char>> buffers;
  buffers.reserve(arrays.size());
  for (const auto& [key, array] : arrays) {
    buffers.push_back(SerializeNpy(array));
    const std::vector<char>& bytes = buffers.back();
    zip_source_t* source = zip_source_buffer(archive, bytes.data(), bytes.size(), 0);
    const std::string member = key + ".npy";
    zip_int64_t index = -1;
    if (source != nullptr) index = zip_file_add(archive, member.c_str(), source, ZIP_FL_ENC_UTF_8);
    if (index < 0) {
      if (source != nullptr) zip_source_free(source);
      const std::string error = zip_strerror(archive);
      zip_discard(archive);
      return Status::Error("writing " + path + ": adding key '" + key + "': " + error);
    }
    // A fixed member time (1980-01-01 00:00, the DOS epoch) rather than the clock's: the same
    // arrays give the same bytes (two generations 2 s apart used to differ in the headers).
    if (zip_file_set_dostime(archive, static_cast<zip_uint64_t>(index), 0, (0 << 9) | (1 << 5) | 1,
                             0) != 0 ||
        zip_set_file_compression(archive, static_cast<zip_uint64_t>(index),
                                 compress ? ZIP_CM_DEFLATE : ZIP_CM_STORE, 0) != 0) {
      const std::string error = zip_strerror(archive);
      zip_discard(archive);
      return Status::Error("writing " + path + ": compression for key '" + key + "': " + error);
    }
  }
  if (zip_close(archive) != 0) {
    const std::string error = zip_strerror(archive);
    zip_discard(archive);
    return Status::Error("writing " + path + ": " + error);
  }
  // libzip writes nothing for an archive without members; numpy writes an empty zip, so do we
  // (22 bytes: the end-of-central-directory record alone).
  if (arrays.empty()) {
    static const char kEmptyZip[22] = {'P', 'K', 5, 6};
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (f == nullptr) return Status::Error("writing " + tmp + ": " + Errno());
    const bool ok = std::fwrite(kEmptyZip, 1, sizeof(kEmptyZip), f) == sizeof(kEmptyZip);
    if (std::fclose(f) != 0 || !ok) return Status::Error("writing " + tmp + ": " + Errno());
  }
  return Status::Ok();
}

}  // namespace

void NpzReader::ZipCloser::operator()(struct zip* archive) const {
  if (archive != nullptr) zip_discard(archive);  // read-only: nothing to write back
}

NpzReader::NpzReader(std::string path, std::unique_ptr<struct zip, ZipCloser> archive,
                     std::vector<std::string> keys, std::vector<std::string> members)
    : path_(std::move(path)),
      archive_(std::move(archive)),
      keys_(std::move(keys)),
      members_(std::move(members)) {}

NpzReader::NpzReader(NpzReader&&) noexcept = default;
NpzReader& NpzReader::operator=(NpzReader&&) noexcept = default;
NpzReader::~NpzReader() = default;

StatusOr<NpzReader> NpzReader::Open(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) return Status::Error(path + ": cannot open: " + Errno());
  if (!S_ISREG(st.st_mode)) return Status::Error(path + ": not a regular file");
  if (st.st_size == 0) {
    return Status::Error(path + ": the file is empty (expected an .npz zip archive)");
  }
  int code = 0;
  // ZIP_CHECKCONS makes libzip compare the local headers with the central directory, so a file
  // cut short or patched in the middle fails here rather than half-way through a member.
  zip_t* raw = zip_open(path.c_str(), ZIP_RDONLY | ZIP_CHECKCONS, &code);
  if (raw == nullptr) {
    std::string hint;
    if (code == ZIP_ER_NOZIP) hint = " (an .npz must be a zip archive, as np.savez writes it)";
    if (code == ZIP_ER_INCONS) hint = " (the archive is truncated or corrupt)";
    return Status::Error(path + ": not a readable .npz: " + ZipErrorString(code) + hint);
  }
  std::unique_ptr<struct zip, ZipCloser> archive(raw);
  const zip_int64_t entries = zip_get_num_entries(raw, 0);
  std::vector<std::string> keys, members;
  for (zip_int64_t i = 0; i < entries; ++i) {
    const char* name = zip_get_name(raw, static_cast<zip_uint64_t>(i), 0);
    if (name == nullptr) return Status::Error(path + ": " + zip_strerror(raw));
    std::string member = name;
    if (!member.empty() && member.back() == '/') continue;  // a directory entry
    std::string key = member;
    if (key.size() > 4 && key.compare(key.size() - 4, 4, ".npy") == 0) key.resize(key.size() - 4);
    keys.push_back(std::move(key));
    members.push_back(std::move(member));
  }
  return NpzReader(path, std::move(archive), std::move(keys), std::move(members));
}

bool NpzReader::Has(const std::string& key) const {
  return std::find(keys_.begin(), keys_.end(), key) != keys_.end();
}

StatusOr<NpyArray> NpzReader::Read(const std::string& key) {
  const auto it = std::find(keys_.begin(), keys_.end(), key);
  const std::string context = path_ + ": key '" + key + "'";
  if (it == keys_.end()) {
    std::string present;
    for (const std::string& k : keys_) present += (present.empty() ? "" : ", ") + k;
    return Status::Error(context + ": no such array in the archive (it has: " +
                         (present.empty() ? "nothing" : present) + ")");
  }
  const std::string& member = members_[it - keys_.begin()];
  zip_stat_t st;
  zip_stat_init(&st);
  if (zip_stat(archive_.get(), member.c_str(), 0, &st) != 0 || !(st.valid & ZIP_STAT_SIZE)) {
    return Status::Error(context + ": " + zip_strerror(archive_.get()));
  }
  zip_file_t* file = zip_fopen(archive_.get(), member.c_str(), 0);
  if (file == nullptr) {
    return Status::Error(context + ": cannot open member '" + member +
                         "': " + zip_strerror(archive_.get()));
  }
  // The declared size is not trusted for the allocation (a corrupt header could claim
  // terabytes); the buffer grows as data actually arrives.
  std::vector<char> bytes;
  bytes.reserve(std::min<zip_uint64_t>(st.size, zip_uint64_t{1} << 28));
  char chunk[1 << 16];
  std::string error;
  while (true) {
    const zip_int64_t n = zip_fread(file, chunk, sizeof(chunk));
    if (n < 0) {
      error = zip_file_strerror(file);
      break;
    }
    if (n == 0) break;
    bytes.insert(bytes.end(), chunk, chunk + n);
    if (bytes.size() > st.size) break;
  }
  zip_fclose(file);
  if (!error.empty()) {
    return Status::Error(context + ": reading member '" + member + "' failed: " + error +
                         " (the archive is corrupt or truncated)");
  }
  if (bytes.size() != st.size) {
    return Status::Error(context + ": member '" + member + "' holds " +
                         std::to_string(bytes.size()) + " bytes, its zip entry says " +
                         std::to_string(st.size) + " (the archive is corrupt)");
  }
  return ParseNpy(bytes, context);
}

Status WriteNpz(const std::string& path,
                const std::vector<std::pair<std::string, NpyArray>>& arrays, bool compress) {
  std::set<std::string> seen;
  for (const auto& entry : arrays) {
    DFC_CHECK(!entry.first.empty()) << "WriteNpz: empty key";
    DFC_CHECK(seen.insert(entry.first).second) << "WriteNpz: duplicate key '" << entry.first << "'";
  }
  DFC_ASSIGN_OR_RETURN(AtomicFile out, AtomicFile::Begin(path));
  // libzip creates and closes the temp file itself; on error ~AtomicFile removes it.
  DFC_RETURN_IF_ERROR(WriteArchive(path, out.path_for_writing(), arrays, compress));
  return out.Commit();
}

}  // namespace dfc::replay
