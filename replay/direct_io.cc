#include "replay/direct_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace dfc::replay {
namespace {

constexpr std::uint64_t kBounceBytes = std::uint64_t{8} << 20;

bool Aligned(const void* p) { return reinterpret_cast<std::uintptr_t>(p) % kBlock == 0; }

// pwrite / pread of exactly n bytes, retrying on EINTR and short transfers. Returns -1 (errno set)
// on failure, or the bytes moved (less than n only for a read that reached end of file).
template <typename Fn>
long long Transfer(Fn&& fn, char* p, std::uint64_t n, std::uint64_t offset) {
  std::uint64_t done = 0;
  while (done < n) {
    const ssize_t r = fn(p + done, n - done, static_cast<off_t>(offset + done));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) return -1;
    if (r == 0) break;
    done += static_cast<std::uint64_t>(r);
  }
  return static_cast<long long>(done);
}

long long PWrite(int fd, const char* p, std::uint64_t n, std::uint64_t offset) {
  return Transfer([fd](char* q, std::uint64_t m, off_t o) { return ::pwrite(fd, q, m, o); },
                  const_cast<char*>(p), n, offset);
}
long long PRead(int fd, char* p, std::uint64_t n, std::uint64_t offset) {
  return Transfer([fd](char* q, std::uint64_t m, off_t o) { return ::pread(fd, q, m, o); }, p, n,
                  offset);
}

}  // namespace

BlockFile::BlockFile(std::string path, int fd, bool direct, std::uint64_t size)
    : path_(std::move(path)), fd_(fd), direct_(direct), size_(size), bounce_(kBounceBytes) {}

BlockFile::BlockFile(BlockFile&& other) noexcept
    : path_(std::move(other.path_)),
      fd_(std::exchange(other.fd_, -1)),
      direct_(other.direct_),
      size_(other.size_),
      bounce_(std::move(other.bounce_)) {}

BlockFile::~BlockFile() {
  if (fd_ >= 0) ::close(fd_);
}

StatusOr<BlockFile> BlockFile::Create(const std::string& path) {
  const int flags = O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC;
  int fd = ::open(path.c_str(), flags | O_DIRECT, 0644);
  bool direct = fd >= 0;
  if (fd < 0 && errno == EINVAL) fd = ::open(path.c_str(), flags, 0644);  // no O_DIRECT here
  if (fd < 0) return Status::Error("cannot create " + path + ": " + std::strerror(errno));
  return BlockFile(path, fd, direct, 0);
}

StatusOr<BlockFile> BlockFile::Open(const std::string& path) {
  const int flags = O_RDONLY | O_CLOEXEC;
  int fd = ::open(path.c_str(), flags | O_DIRECT);
  bool direct = fd >= 0;
  if (fd < 0 && errno == EINVAL) fd = ::open(path.c_str(), flags);
  if (fd < 0) return Status::Error("cannot open " + path + ": " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    ::close(fd);
    return Status::Error("cannot stat " + path + ": " + std::strerror(errno));
  }
  return BlockFile(path, fd, direct, static_cast<std::uint64_t>(st.st_size));
}

Status BlockFile::Fail(const std::string& what) const {
  return Status::Error(what + " " + path_ + ": " + std::strerror(errno));
}

bool BlockFile::DisableDirect() {
  const int flags = ::fcntl(fd_, F_GETFL);
  if (flags < 0 || ::fcntl(fd_, F_SETFL, flags & ~O_DIRECT) != 0) return false;
  direct_ = false;
  return true;
}

Status BlockFile::WriteAt(const void* data, std::uint64_t bytes, std::uint64_t offset) {
  DFC_CHECK(offset % kBlock == 0) << "unaligned write offset " << offset;
  const char* src = static_cast<const char*>(data);
  if (!direct_) {
    if (PWrite(fd_, src, bytes, offset) != static_cast<long long>(bytes)) {
      return Fail("cannot write");
    }
    return Status::Ok();
  }
  std::uint64_t done = 0;
  if (Aligned(src)) {
    const std::uint64_t body = bytes / kBlock * kBlock;
    if (body > 0 && PWrite(fd_, src, body, offset) != static_cast<long long>(body)) {
      if (errno == EINVAL && DisableDirect()) return WriteAt(data, bytes, offset);
      return Fail("cannot write");
    }
    done = body;
  }
  while (done < bytes) {  // the rest through the bounce buffer, the last block zero-padded
    const std::uint64_t n = std::min(bytes - done, kBounceBytes);
    const std::uint64_t padded = (n + kBlock - 1) / kBlock * kBlock;
    std::memcpy(bounce_.data(), src + done, n);
    std::memset(bounce_.data() + n, 0, padded - n);
    if (PWrite(fd_, bounce_.data(), padded, offset + done) != static_cast<long long>(padded)) {
      if (errno == EINVAL && DisableDirect())
        return WriteAt(src + done, bytes - done, offset + done);
      return Fail("cannot write");
    }
    done += n;
  }
  return Status::Ok();
}

Status BlockFile::ReadAt(void* data, std::uint64_t bytes, std::uint64_t offset) {
  DFC_CHECK(offset % kBlock == 0) << "unaligned read offset " << offset;
  char* dst = static_cast<char*>(data);
  if (!direct_) {
    if (PRead(fd_, dst, bytes, offset) != static_cast<long long>(bytes)) {
      return Fail("cannot read");
    }
    return Status::Ok();
  }
  std::uint64_t done = 0;
  if (Aligned(dst)) {
    const std::uint64_t body = bytes / kBlock * kBlock;
    if (body > 0 && PRead(fd_, dst, body, offset) != static_cast<long long>(body)) {
      if (errno == EINVAL && DisableDirect()) return ReadAt(data, bytes, offset);
      return Fail("cannot read");
    }
    done = body;
  }
  while (done < bytes) {
    const std::uint64_t n = std::min(bytes - done, kBounceBytes);
    const std::uint64_t padded = (n + kBlock - 1) / kBlock * kBlock;
    const long long got = PRead(fd_, bounce_.data(), padded, offset + done);  // may stop at EOF
    if (got < 0 && errno == EINVAL && DisableDirect()) {
      return ReadAt(dst + done, bytes - done, offset + done);
    }
    if (got < 0) return Fail("cannot read");
    if (got < static_cast<long long>(n)) {
      return Status::Error("cannot read " + path_ + ": the file ends before the data (truncated?)");
    }
    std::memcpy(dst + done, bounce_.data(), n);
    done += n;
  }
  return Status::Ok();
}

Status BlockFile::SyncAndClose() {
  Status s;
  if (::fsync(fd_) != 0) s = Fail("cannot fsync");
  if (::close(fd_) != 0 && s.ok()) s = Fail("cannot close");
  fd_ = -1;
  return s;
}

}  // namespace dfc::replay
