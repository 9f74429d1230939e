#include "common/checkpoint/checkpoint_io.h"

#include <fcntl.h>
#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>
#include <system_error>
#include <utility>

#include "common/atomic_file.h"
#include "common/check.h"
#include "common/crc32.h"

namespace dfc::checkpoint {
namespace {

namespace fs = std::filesystem;

constexpr std::size_t kHeaderBytes = 20;  // magic (8) + length (8) + crc32 (4)

std::string Errno(const std::string& what, const std::string& path) {
  return what + " " + path + ": " + std::strerror(errno);
}

// The step in a name "ckpt-<digits>.pb", or nullopt for any other name (temp files included).
std::optional<std::int64_t> StepFromName(const std::string& name) {
  constexpr std::string_view kPrefix = "ckpt-", kSuffix = ".pb";
  if (name.size() <= kPrefix.size() + kSuffix.size() || !name.starts_with(kPrefix) ||
      !name.ends_with(kSuffix)) {
    return std::nullopt;
  }
  const std::string digits =
      name.substr(kPrefix.size(), name.size() - kPrefix.size() - kSuffix.size());
  if (digits.size() > 18 ||
      !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    return std::nullopt;
  }
  return std::stoll(digits);
}

// run_dir/checkpoints when it exists, else run_dir when it holds checkpoints itself.
StatusOr<fs::path> CheckpointDir(const std::string& run_dir) {
  std::error_code ec;
  const fs::path nested = fs::path(run_dir) / "checkpoints";
  if (fs::is_directory(nested, ec)) return nested;
  if (fs::is_directory(run_dir, ec)) return fs::path(run_dir);
  return Status::Error(run_dir + ": no such directory (expected a run directory holding " +
                       "checkpoints/ckpt-<step>.pb)");
}

struct Entry {
  std::int64_t step;
  fs::path path;
};

// Checkpoints in `dir`, oldest step first.
StatusOr<std::vector<Entry>> ScanDir(const fs::path& dir) {
  std::vector<Entry> entries;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::optional<std::int64_t> step = StepFromName(it->path().filename().string());
    if (step && it->is_regular_file(ec)) entries.push_back({*step, it->path()});
  }
  if (ec) return Status::Error("cannot list " + dir.string() + ": " + ec.message());
  std::sort(entries.begin(), entries.end(),
            [](const Entry& a, const Entry& b) { return a.step < b.step; });
  return entries;
}

// Temp files of writers that crashed before their rename. With one writer per run directory, any
// temp file other than the one being written now is such a leftover; they would fill the disk.
void RemoveStaleTempFiles(const fs::path& dir) {
  std::error_code ec;
  std::vector<fs::path> stale;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.starts_with(".ckpt-") && name.find(".pb.tmp.") != std::string::npos) {
      stale.push_back(it->path());
    }
  }
  for (const fs::path& p : stale) fs::remove(p, ec);  // best effort: they are only wasted space
}

StatusOr<std::string> ReadWholeFile(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return Status::Error(Errno("cannot open checkpoint", path));
  struct stat st;
  if (::fstat(fd, &st) != 0) {
    const Status s = Status::Error(Errno("cannot stat", path));
    ::close(fd);
    return s;
  }
  std::string bytes(static_cast<std::size_t>(st.st_size), '\0');
  std::size_t got = 0;
  while (got < bytes.size()) {
    const ssize_t n = ::read(fd, bytes.data() + got, bytes.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const Status s = Status::Error(Errno("cannot read", path));
      ::close(fd);
      return s;
    }
    if (n == 0) break;  // shrank under us; the length check below reports it
    got += static_cast<std::size_t>(n);
  }
  ::close(fd);
  bytes.resize(got);
  return bytes;
}

StatusOr<Checkpoint> ReadCheckpointFile(const std::string& path) {
  DFC_ASSIGN_OR_RETURN(auto file, ReadWholeFile(path));
  const std::string& bytes = file;
  if (bytes.size() < 8 || std::memcmp(bytes.data(), kCheckpointMagic, 8) != 0) {
    return Status::Error(path + ": not a dfc checkpoint (expected the magic 'DFCCKPT1' at the " +
                         "start)");
  }
  if (bytes.size() < kHeaderBytes) {
    return Status::Error(path + ": truncated checkpoint: " + std::to_string(bytes.size()) +
                         " bytes, shorter than the " + std::to_string(kHeaderBytes) +
                         "-byte header");
  }
  std::uint64_t length;
  std::uint32_t stored_crc;
  std::memcpy(&length, bytes.data() + 8, 8);
  std::memcpy(&stored_crc, bytes.data() + 16, 4);
  const std::uint64_t available = bytes.size() - kHeaderBytes;
  if (length > available) {
    return Status::Error(path + ": truncated checkpoint: the header announces " +
                         std::to_string(length) + " payload bytes, the file holds " +
                         std::to_string(available));
  }
  if (length < available) {
    return Status::Error(path + ": corrupt checkpoint: " + std::to_string(available - length) +
                         " unexpected bytes after the " + std::to_string(length) + "-byte payload");
  }
  const char* payload = bytes.data() + kHeaderBytes;
  const std::uint32_t crc = Crc32(payload, length);
  if (crc != stored_crc) {
    char buf[96];
    std::snprintf(buf, sizeof(buf), "CRC mismatch (stored %08x, computed %08x)", stored_crc, crc);
    return Status::Error(path + ": corrupt checkpoint: " + buf);
  }
  if (length > static_cast<std::uint64_t>(INT_MAX)) {
    return Status::Error(path + ": checkpoint payload of " + std::to_string(length) +
                         " bytes exceeds Protobuf's 2 GiB message limit");
  }
  // A CodedInputStream with the total-bytes limit raised to the maximum: Protobuf's historical
  // 64 MB default would refuse checkpoints of large networks.
  google::protobuf::io::ArrayInputStream array(payload, static_cast<int>(length));
  google::protobuf::io::CodedInputStream coded(&array);
  coded.SetTotalBytesLimit(INT_MAX);
  Checkpoint ckpt;
  if (!ckpt.ParseFromCodedStream(&coded) || !coded.ConsumedEntireMessage()) {
    return Status::Error(path +
                         ": checkpoint payload does not parse as dfc.checkpoint.Checkpoint " +
                         "(written by an incompatible program?)");
  }
  if (ckpt.version() == 0 || ckpt.version() > kCheckpointVersion) {
    return Status::Error(path + ": checkpoint format version " + std::to_string(ckpt.version()) +
                         ", this dfc reads version " + std::to_string(kCheckpointVersion));
  }
  return ckpt;
}

}  // namespace

std::string CheckpointPath(const std::string& run_dir, std::int64_t step) {
  char name[48];
  std::snprintf(name, sizeof(name), "ckpt-%010lld.pb", static_cast<long long>(step));
  return (fs::path(run_dir) / "checkpoints" / name).string();
}

Status WriteCheckpoint(const Checkpoint& ckpt, const std::string& run_dir, int keep_last) {
  if (ckpt.step() < 0) {
    return Status::Error("cannot write a checkpoint for negative step " +
                         std::to_string(ckpt.step()));
  }
  if (ckpt.version() != 0 && ckpt.version() != kCheckpointVersion) {
    return Status::Error("cannot write checkpoint format version " +
                         std::to_string(ckpt.version()) + ", this dfc writes version " +
                         std::to_string(kCheckpointVersion));
  }
  const fs::path path = CheckpointPath(run_dir, ckpt.step());
  const fs::path dir = path.parent_path();
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return Status::Error("cannot create " + dir.string() + ": " + ec.message());

  // proto3 leaves a zero `version` out of the encoding, and field 1 sorts first, so prepending its
  // encoding (tag 0x08, varint) yields exactly the bytes of the message with version set, without
  // copying a message of tens of MB just to stamp one field.
  const bool stamp_version = ckpt.version() == 0;
  const std::size_t stamp_bytes = stamp_version ? 2 : 0;
  static_assert(kCheckpointVersion < 128, "the version stamp assumes a one-byte varint");
  const std::size_t message_bytes = ckpt.ByteSizeLong();
  if (message_bytes + stamp_bytes > static_cast<std::size_t>(INT_MAX)) {
    return Status::Error("checkpoint at step " + std::to_string(ckpt.step()) + " is " +
                         std::to_string(message_bytes) +
                         " bytes, over Protobuf's 2 GiB message limit");
  }
  std::string bytes(kHeaderBytes + stamp_bytes + message_bytes, '\0');
  char* payload = bytes.data() + kHeaderBytes;
  if (stamp_version) {
    payload[0] = 0x08;
    payload[1] = static_cast<char>(kCheckpointVersion);
  }
  if (!ckpt.SerializeToArray(payload + stamp_bytes, static_cast<int>(message_bytes))) {
    return Status::Error("cannot serialise the checkpoint at step " + std::to_string(ckpt.step()));
  }
  const std::uint64_t length = stamp_bytes + message_bytes;
  const std::uint32_t crc = Crc32(payload, length);
  std::memcpy(bytes.data(), kCheckpointMagic, 8);
  std::memcpy(bytes.data() + 8, &length, 8);
  std::memcpy(bytes.data() + 16, &crc, 4);
  DFC_RETURN_IF_ERROR(WriteFileAtomically(path.string(), bytes));
  RemoveStaleTempFiles(dir);

  if (keep_last <= 0) return Status::Ok();
  DFC_ASSIGN_OR_RETURN_CTX(const std::vector<Entry> entries, ScanDir(dir),
                           "checkpoint written to " + path.string());
  // Newest first; the one just written always survives, and counts toward keep_last.
  std::vector<Entry> others;
  for (const Entry& e : entries) {
    if (e.path.filename() != path.filename()) others.push_back(e);
  }
  const std::size_t keep_others = static_cast<std::size_t>(keep_last - 1);
  if (others.size() <= keep_others) return Status::Ok();
  for (std::size_t i = 0; i + keep_others < others.size(); ++i) {  // oldest first
    fs::remove(others[i].path, ec);
    if (ec) {
      return Status::Error("checkpoint written to " + path.string() + ", but cannot delete the " +
                           "old checkpoint " + others[i].path.string() + ": " + ec.message());
    }
  }
  return Status::Ok();
}

StatusOr<std::vector<std::string>> ListCheckpoints(const std::string& run_dir) {
  DFC_ASSIGN_OR_RETURN(auto dir, CheckpointDir(run_dir));
  DFC_ASSIGN_OR_RETURN(auto entries, ScanDir(dir));
  std::vector<std::string> paths;
  for (const Entry& e : entries) paths.push_back(e.path.string());
  return paths;
}

StatusOr<std::string> LatestCheckpointPath(const std::string& run_dir) {
  DFC_ASSIGN_OR_RETURN(auto dir, CheckpointDir(run_dir));
  DFC_ASSIGN_OR_RETURN(auto entries, ScanDir(dir));
  if (entries.empty()) {
    return Status::Error("no checkpoints in " + dir.string() +
                         " (expected files named ckpt-<step>.pb)");
  }
  return entries.back().path.string();
}

StatusOr<Checkpoint> ReadCheckpoint(const std::string& path) {
  std::error_code ec;
  if (!fs::is_directory(path, ec)) return ReadCheckpointFile(path);
  DFC_ASSIGN_OR_RETURN(auto latest, LatestCheckpointPath(path));
  return ReadCheckpointFile(latest);
}

void AddTensor(Checkpoint* ckpt, const std::string& name, std::span<const float> values,
               std::vector<std::int64_t> shape) {
  DFC_CHECK(FindTensor(*ckpt, name) == nullptr) << "tensor '" << name << "' added twice";
  if (shape.empty()) shape.push_back(static_cast<std::int64_t>(values.size()));
  std::int64_t elements = 1;
  for (const std::int64_t d : shape) elements *= d;
  DFC_CHECK(elements == static_cast<std::int64_t>(values.size()))
      << "tensor '" << name << "': shape holds " << elements << " elements, values "
      << values.size();
  Tensor* t = ckpt->add_tensors();
  t->set_name(name);
  t->mutable_shape()->Add(shape.begin(), shape.end());
  t->mutable_values()->Resize(static_cast<int>(values.size()), 0.0f);
  if (!values.empty()) {
    std::memcpy(t->mutable_values()->mutable_data(), values.data(), values.size_bytes());
  }
}

const Tensor* FindTensor(const Checkpoint& ckpt, const std::string& name) {
  for (const Tensor& t : ckpt.tensors()) {
    if (t.name() == name) return &t;
  }
  return nullptr;
}

Status ReadTensor(const Checkpoint& ckpt, const std::string& name, std::span<float> out) {
  const Tensor* t = FindTensor(ckpt, name);
  if (t == nullptr) {
    std::string names;
    for (int i = 0; i < ckpt.tensors_size() && i < 8; ++i) {
      names += (i ? ", " : "") + ckpt.tensors(i).name();
    }
    if (ckpt.tensors_size() > 8) names += ", ...";
    return Status::Error("checkpoint at step " + std::to_string(ckpt.step()) + " has no tensor '" +
                         name + "' (it has " + std::to_string(ckpt.tensors_size()) + " tensors" +
                         (names.empty() ? "" : ": " + names) + ")");
  }
  const std::size_t held = static_cast<std::size_t>(t->values_size());
  if (held != out.size()) {
    return Status::Error("tensor '" + name + "' in the checkpoint at step " +
                         std::to_string(ckpt.step()) + " holds " + std::to_string(held) +
                         " floats, expected " + std::to_string(out.size()) +
                         " (a different network size in the config?)");
  }
  if (held > 0) std::memcpy(out.data(), t->values().data(), out.size_bytes());
  return Status::Ok();
}

void SetCounter(Checkpoint* ckpt, const std::string& name, std::int64_t value) {
  for (Counter& c : *ckpt->mutable_counters()) {
    if (c.name() == name) {
      c.set_value(value);
      return;
    }
  }
  Counter* c = ckpt->add_counters();
  c->set_name(name);
  c->set_value(value);
}

StatusOr<std::int64_t> GetCounter(const Checkpoint& ckpt, const std::string& name) {
  for (const Counter& c : ckpt.counters()) {
    if (c.name() == name) return c.value();
  }
  return Status::Error("checkpoint at step " + std::to_string(ckpt.step()) + " has no counter '" +
                       name + "'");
}

}  // namespace dfc::checkpoint
