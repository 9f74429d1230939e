#include "common/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>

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

}  // namespace

Status WriteFileAtomically(const std::string& path, std::string_view bytes) {
  const fs::path target(path);
  if (target.filename().empty()) {
    return Status::Error("cannot write " + path + ": the path names a directory, not a file");
  }
  const std::string tmp = TempPath(target);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return Status::Error(Errno("cannot create temp file", tmp)).WithContext(path);

  // write, fsync, close; on any failure the temp file goes and the old file stays.
  Status s = WriteAll(fd, bytes, tmp);
  if (s.ok() && ::fsync(fd) != 0) s = Status::Error(Errno("cannot fsync", tmp));
  if (::close(fd) != 0 && s.ok()) s = Status::Error(Errno("cannot close", tmp));
  if (s.ok() && ::rename(tmp.c_str(), path.c_str()) != 0) {
    s = Status::Error(Errno("cannot rename " + tmp + " to", path));
  }
  if (!s.ok()) {
    ::unlink(tmp.c_str());
    return s.WithContext(path);
  }

  // The rename is durable only once the directory entry is.
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0) return Status::Error(Errno("cannot open directory", dir.string())).WithContext(path);
  const bool synced = ::fsync(dfd) == 0;
  ::close(dfd);
  if (!synced)
    return Status::Error(Errno("cannot fsync directory", dir.string())).WithContext(path);
  return Status::Ok();
}

}  // namespace dfc
