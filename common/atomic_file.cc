#include "common/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <utility>

#include "common/check.h"

namespace dfc {
namespace {

namespace fs = std::filesystem;

std::string Errno(const std::string& what, const std::string& path) {
  return what + " " + path + ": " + std::strerror(errno);
}

Status WriteAll(int fd, std::string_view bytes, const std::string& path) {
  const char* data = bytes.data();
  std::size_t left = bytes.size();
  while (left > 0) {
    // Linux writes at most ~2 GiB per call; 1 GiB pieces stay well inside that.
    const ssize_t n = ::write(fd, data, std::min<std::size_t>(left, std::size_t{1} << 30));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return Status::Error(Errno("cannot write", path));
    data += n;
    left -= static_cast<std::size_t>(n);
  }
  return Status::Ok();
}

// ".<name>.tmp.<pid>.<n>": hidden, and unique per process and call, so concurrent writers of one
// path never share a temp file.
std::string TempPath(const fs::path& path) {
  static std::atomic<unsigned> counter{0};
  // Built with += because "." + std::string trips GCC 12's false -Wrestrict positive.
  std::string name = ".";
  name += path.filename().string();
  name += ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  return (path.parent_path() / name).string();
}

// fsync through a descriptor opened read-only with `flags`: on Linux that flushes a file's data
// and a directory's entries alike.
Status Fsync(const std::string& path, int flags, const char* what) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | flags);
  if (fd < 0)
    return Status::Error(Errno(std::string("cannot open ") + what + " to fsync it", path));
  const bool synced = ::fsync(fd) == 0;
  const int error = errno;
  ::close(fd);
  if (!synced) {
    errno = error;
    return Status::Error(Errno(std::string("cannot fsync ") + what, path));
  }
  return Status::Ok();
}

// The test hook of the header: dies like a writer killed between its write and its rename.
void MaybeKillBeforeRename(const std::string& path) {
  const char* hook = std::getenv("DFC_TEST_KILL_BEFORE_RENAME");
  if (hook != nullptr && *hook != '\0' && path.find(hook) != std::string::npos) {
    std::raise(SIGKILL);
  }
}

}  // namespace

StatusOr<AtomicFile> AtomicFile::Begin(const std::string& path) {
  const fs::path target(path);
  if (target.filename().empty()) {
    return Status::Error("cannot write " + path + ": the path names a directory, not a file");
  }
  return AtomicFile(path, TempPath(target));
}

AtomicFile::AtomicFile(std::string path, std::string tmp)
    : path_(std::move(path)), tmp_(std::move(tmp)) {}

AtomicFile::AtomicFile(AtomicFile&& other) noexcept
    : path_(std::move(other.path_)), tmp_(std::move(other.tmp_)), done_(other.done_) {
  other.done_ = true;
}

AtomicFile::~AtomicFile() {
  if (!done_) ::unlink(tmp_.c_str());  // the writer may not have created it: ENOENT is fine
}

Status AtomicFile::Commit() {
  DFC_CHECK(!done_) << "AtomicFile::Commit called twice for " << path_;
  done_ = true;
  Status s = FsyncFile(tmp_);
  if (s.ok()) {
    MaybeKillBeforeRename(path_);
    if (::rename(tmp_.c_str(), path_.c_str()) != 0) {
      s = Status::Error(Errno("cannot rename " + tmp_ + " to", path_));
    }
  }
  if (!s.ok()) {
    ::unlink(tmp_.c_str());
    return s.WithContext(path_);
  }
  // The rename is durable only once the directory entry is.
  return FsyncDirectory(DirectoryOf(path_)).WithContext(path_);
}

Status WriteFileAtomically(const std::string& path, std::string_view bytes) {
  DFC_ASSIGN_OR_RETURN(AtomicFile file, AtomicFile::Begin(path));
  const std::string& tmp = file.path_for_writing();
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return Status::Error(Errno("cannot create temp file", tmp)).WithContext(path);
  Status s = WriteAll(fd, bytes, tmp);
  if (::close(fd) != 0 && s.ok()) s = Status::Error(Errno("cannot close", tmp));
  DFC_RETURN_IF_ERROR_CTX(s, path);  // ~AtomicFile removes the temp file
  return file.Commit();
}

Status FsyncFile(const std::string& path) { return Fsync(path, 0, "file"); }

Status FsyncDirectory(const std::string& path) { return Fsync(path, O_DIRECTORY, "directory"); }

std::string DirectoryOf(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  return parent.empty() ? std::string(".") : parent.string();
}

}  // namespace dfc
