// WalWriter (replay/wal.h): appends, group fsync (on the writer's sync thread or inline), segments.
#include "replay/wal.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/uio.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <condition_variable>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <system_error>
#include <thread>
#include <utility>

#include "common/atomic_file.h"
#include "replay/wal_format.h"

namespace dfc::replay {
namespace {

using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

std::string Errno(const std::string& what, const std::string& path) {
  return what + " " + path + ": " + std::strerror(errno);
}

// writev of header + payload, resuming after short writes and EINTR.
bool WriteRecord(int fd, const std::uint8_t* header, const std::uint8_t* payload,
                 std::size_t bytes) {
  iovec iov[2] = {{const_cast<std::uint8_t*>(header), kWalHeaderBytes},
                  {const_cast<std::uint8_t*>(payload), bytes}};
  int first = 0, count = bytes > 0 ? 2 : 1;
  while (count > 0) {
    const ssize_t n = ::writev(fd, iov + first, count);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    std::size_t done = static_cast<std::size_t>(n);
    while (count > 0 && done >= iov[first].iov_len) {
      done -= iov[first].iov_len;
      ++first;
      --count;
    }
    if (count > 0) {
      iov[first].iov_base = static_cast<std::uint8_t*>(iov[first].iov_base) + done;
      iov[first].iov_len -= done;
    }
  }
  return true;
}

}  // namespace

struct WalWriter::Impl {
  struct Closed {
    std::string path;
    std::uint64_t first_lsn = 0;
    std::int64_t bytes = 0;
  };

  WalOptions options;
  Clock::duration deadline{};
  int dir_fd = -1;
  // The segment being written.
  int fd = -1;
  std::string path;
  std::uint64_t first_lsn = 0;
  std::int64_t segment_size = 0;
  bool roll_due = false;
  std::vector<Closed> closed;  // older segments still on disk, in LSN order
  std::int64_t closed_bytes = 0;

  std::uint64_t next_lsn = 1;
  std::uint64_t last_lsn = 0;
  std::uint8_t header[kWalHeaderBytes] = {};
  // The group not yet handed to a sync: how many records, since when.
  int group_records = 0;
  Clock::time_point group_start{};
  Status failed;  // the first I/O error; every later call returns it

  // Shared with the sync thread (under mu, except the atomics).
  std::atomic<std::uint64_t> durable{0};
  std::atomic<std::int64_t> syncs{0};
  std::atomic<std::int64_t> sync_ns{0};
  std::mutex mu;
  std::condition_variable wake, done;
  std::uint64_t requested = 0;  // the highest LSN handed to the thread
  std::uint64_t taken = 0;      // ... and the highest it has started a sync for
  // When the oldest record arrived of those taken (in the running sync), and of those handed but
  // not yet taken: lag_ms.
  Clock::time_point taken_start{}, handed_start{};
  bool dir_dirty = false;  // a created segment whose directory entry is not yet synced
  bool busy = false;
  bool stop = false;
  Status thread_failed;
  std::thread thread;

  ~Impl() {
    StopThread();
    if (fd >= 0) ::close(fd);
    if (dir_fd >= 0) ::close(dir_fd);
  }

  // fdatasync of the segment (and fsync of the directory when a segment was created since the
  // last one), timed. Called with `fd` stable: by the sync thread while it is busy, or inline.
  Status SyncFiles(int file, bool dir) {
    const auto t0 = Clock::now();
    if (::fdatasync(file) != 0) return Status::Error(Errno("cannot fdatasync", path));
    if (dir && ::fsync(dir_fd) != 0) {
      return Status::Error(Errno("cannot fsync the write-ahead log directory", options.dir));
    }
    sync_ns += std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - t0).count();
    ++syncs;
    return Status::Ok();
  }

  void ThreadLoop() {
    std::unique_lock<std::mutex> lock(mu);
    for (;;) {
      wake.wait(lock, [&] { return stop || requested > durable.load(); });
      if (requested <= durable.load()) return;  // stopping, nothing left to sync
      const std::uint64_t target = requested;
      taken = target;
      taken_start = handed_start;
      const bool dir = std::exchange(dir_dirty, false);
      const int file = fd;
      busy = true;
      lock.unlock();
      Status s = SyncFiles(file, dir);
      lock.lock();
      busy = false;
      if (!s.ok()) {
        thread_failed = s;
        done.notify_all();
        return;  // durable stays where it was: nothing past it is acknowledged
      }
      durable.store(target);
      done.notify_all();
    }
  }

  void StopThread() {
    if (!thread.joinable()) return;
    {
      std::lock_guard<std::mutex> lock(mu);
      stop = true;
    }
    wake.notify_all();
    thread.join();
  }

  Status Failed() {
    if (!failed.ok()) return failed;
    if (options.sync_thread) {
      std::lock_guard<std::mutex> lock(mu);
      if (!thread_failed.ok()) failed = thread_failed;
    }
    return failed;
  }

  // Hands the unsynced records to a sync: the thread's, or this one's.
  Status StartSync() {
    if (group_records == 0) return Status::Ok();
    group_records = 0;
    if (!options.sync_thread) {
      const Status s = SyncFiles(fd, std::exchange(dir_dirty, false));
      if (!s.ok()) return failed = s;
      durable.store(last_lsn);
      return Status::Ok();
    }
    {
      std::lock_guard<std::mutex> lock(mu);
      if (!thread_failed.ok()) return failed = thread_failed;
      if (requested == taken) handed_start = group_start;
      requested = last_lsn;
    }
    wake.notify_one();
    return Status::Ok();
  }

  // Every record durable, and the directory entry of the current segment; the thread idle.
  Status SyncAll() {
    DFC_RETURN_IF_ERROR(Failed());
    DFC_RETURN_IF_ERROR(StartSync());
    bool dir = false;
    {
      std::unique_lock<std::mutex> lock(mu);
      done.wait(lock, [&] { return !thread_failed.ok() || (!busy && durable.load() >= last_lsn); });
      if (!thread_failed.ok()) return failed = thread_failed;
      dir = std::exchange(dir_dirty, false);
    }
    // A segment created with no record synced since (Open, Roll): its entry, synced here while
    // the thread is idle.
    if (dir && ::fsync(dir_fd) != 0) {
      return failed =
                 Status::Error(Errno("cannot fsync the write-ahead log directory", options.dir));
    }
    return Status::Ok();
  }

  // Creates the segment whose first record is next_lsn and makes it the one written.
  Status CreateSegment() {
    const std::string name = wal_format::SegmentName(next_lsn);
    const std::string p = (fs::path(options.dir) / name).string();
    const int f = ::open(p.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_APPEND | O_CLOEXEC, 0644);
    if (f < 0) return failed = Status::Error(Errno("cannot create the write-ahead log segment", p));
    {
      std::lock_guard<std::mutex> lock(mu);  // the sync thread is idle (SyncAll) or not running
      fd = f;
      path = p;
      dir_dirty = true;
    }
    first_lsn = next_lsn;
    segment_size = 0;
    return Status::Ok();
  }

  // The current segment synced and closed (it joins `closed`), a new one created.
  Status Roll() {
    DFC_RETURN_IF_ERROR(SyncAll());
    closed.push_back({path, first_lsn, segment_size});
    closed_bytes += segment_size;
    ::close(fd);
    fd = -1;
    roll_due = false;
    DFC_RETURN_IF_ERROR(CreateSegment());
    return Status::Ok();
  }
};

WalWriter::WalWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

WalWriter::~WalWriter() {
  if (impl_ == nullptr) return;
  (void)impl_->SyncAll();  // best effort: what is not synced here is a torn or lost tail
}

StatusOr<std::unique_ptr<WalWriter>> WalWriter::Open(WalOptions options, std::uint64_t next_lsn) {
  if (options.dir.empty()) {
    return Status::Error("the write-ahead log needs a directory (WalOptions::dir is empty)");
  }
  if (next_lsn == 0) {
    return Status::Error("write-ahead log " + options.dir +
                         ": LSNs start at 1; open with next_lsn = the recovery's last_lsn + 1");
  }
  if (!(options.sync_every_ms >= 0) || options.segment_bytes <= 0) {
    return Status::Error("write-ahead log " + options.dir +
                         ": sync_every_ms must be >= 0 and segment_bytes > 0");
  }
  std::error_code ec;
  const bool existed = fs::exists(options.dir, ec);
  fs::create_directories(options.dir, ec);
  if (ec) {
    return Status::Error("cannot create the write-ahead log directory " + options.dir + ": " +
                         ec.message());
  }
  if (!existed) {
    DFC_RETURN_IF_ERROR_CTX(FsyncDirectory(DirectoryOf(fs::absolute(options.dir).string())),
                            "making the write-ahead log directory " + options.dir + " durable");
  }

  auto impl = std::make_unique<Impl>();
  impl->options = options;
  impl->deadline = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double, std::milli>(options.sync_every_ms));
  impl->dir_fd = ::open(options.dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (impl->dir_fd < 0) {
    return Status::Error(Errno("cannot open the write-ahead log directory", options.dir));
  }

  // The last segment ends after its last good record: a torn tail (or trailing damage) is cut
  // away, and a segment left with nothing is removed, before the LSNs continue in a new segment.
  DFC_ASSIGN_OR_RETURN(std::vector<wal_format::SegmentFile> segments,
                       wal_format::ListSegments(options.dir));
  std::uint64_t log_last = 0;
  bool removed = false;
  while (!segments.empty()) {
    const wal_format::SegmentFile& last = segments.back();
    DFC_ASSIGN_OR_RETURN(const wal_format::Scan scan,
                         wal_format::ScanSegmentFile(last.path, true, [](const auto&) {}));
    if (scan.good_end == 0) {
      if (::unlink(last.path.c_str()) != 0) {
        return Status::Error(Errno("cannot remove the empty write-ahead log segment", last.path));
      }
      removed = true;
      segments.pop_back();
      continue;
    }
    const std::uint64_t size = fs::file_size(last.path, ec);
    if (ec) return Status::Error("cannot stat " + last.path + ": " + ec.message());
    if (scan.good_end < size && ::truncate(last.path.c_str(), static_cast<off_t>(scan.good_end))) {
      return Status::Error(Errno("cannot truncate the torn tail of", last.path));
    }
    // A writer killed with records in the page cache left them unsynced: synced here, so that
    // what the log holds before next_lsn is durable as Open reports it.
    DFC_RETURN_IF_ERROR(FsyncFile(last.path));
    log_last = scan.last_lsn;
    break;
  }
  if (removed && ::fsync(impl->dir_fd) != 0) {
    return Status::Error(Errno("cannot fsync the write-ahead log directory", options.dir));
  }
  if (log_last >= next_lsn) {
    return Status::Error("write-ahead log " + options.dir + " already holds LSN " +
                         std::to_string(log_last) + ", but the writer was asked to continue at " +
                         std::to_string(next_lsn) +
                         ": open it with next_lsn = the recovery's last_lsn + 1");
  }
  for (const wal_format::SegmentFile& s : segments) {
    const std::int64_t bytes = static_cast<std::int64_t>(fs::file_size(s.path, ec));
    if (ec) return Status::Error("cannot stat " + s.path + ": " + ec.message());
    impl->closed.push_back({s.path, s.first_lsn, bytes});
    impl->closed_bytes += bytes;
  }

  impl->next_lsn = next_lsn;
  impl->last_lsn = next_lsn - 1;
  impl->durable.store(next_lsn - 1);  // what is on disk already was synced by its writer or Open
  impl->requested = impl->taken = next_lsn - 1;
  DFC_RETURN_IF_ERROR(impl->CreateSegment());
  Impl* raw = impl.get();
  if (options.sync_thread) raw->thread = std::thread([raw] { raw->ThreadLoop(); });
  DFC_RETURN_IF_ERROR(raw->SyncAll());  // the new segment's directory entry
  return std::unique_ptr<WalWriter>(new WalWriter(std::move(impl)));
}

StatusOr<std::uint64_t> WalWriter::Append(const WalKey& key, const std::uint8_t* payload,
                                          std::size_t bytes) {
  Impl& w = *impl_;
  DFC_RETURN_IF_ERROR(w.Failed());
  if (bytes > kWalMaxPayloadBytes) {
    return Status::Error("write-ahead log: a payload of " + std::to_string(bytes) +
                         " bytes is larger than a record may hold (" +
                         std::to_string(kWalMaxPayloadBytes) + "); send smaller batches");
  }
  if (w.roll_due) DFC_RETURN_IF_ERROR(w.Roll());
  const std::uint64_t lsn = w.next_lsn;
  wal_format::EncodeHeader(key, lsn, payload, bytes, w.header);
  if (!WriteRecord(w.fd, w.header, payload, bytes)) {
    // A partial record may be in the file: recovery drops it as a torn tail.
    return w.failed = Status::Error(Errno("cannot append to the write-ahead log", w.path));
  }
  ++w.next_lsn;
  w.last_lsn = lsn;
  w.segment_size += static_cast<std::int64_t>(kWalHeaderBytes + bytes);
  const Clock::time_point now = Clock::now();
  if (w.group_records++ == 0) w.group_start = now;
  const bool count_due =
      w.options.sync_every_records > 0 && w.group_records >= w.options.sync_every_records;
  if (count_due || now - w.group_start >= w.deadline) DFC_RETURN_IF_ERROR(w.StartSync());
  if (w.segment_size >= w.options.segment_bytes) w.roll_due = true;
  return lsn;
}

Status WalWriter::MaybeSync(std::chrono::steady_clock::time_point now) {
  Impl& w = *impl_;
  DFC_RETURN_IF_ERROR(w.Failed());
  if (w.group_records > 0 && now - w.group_start >= w.deadline) return w.StartSync();
  return Status::Ok();
}

Status WalWriter::Sync() { return impl_->SyncAll(); }

std::uint64_t WalWriter::durable_lsn() const { return impl_->durable.load(); }
std::uint64_t WalWriter::last_lsn() const { return impl_->last_lsn; }
std::int64_t WalWriter::bytes() const { return impl_->closed_bytes + impl_->segment_size; }
std::int64_t WalWriter::syncs() const { return impl_->syncs.load(); }
double WalWriter::sync_seconds() const { return impl_->sync_ns.load() * 1e-9; }

double WalWriter::lag_ms(std::chrono::steady_clock::time_point now) const {
  Impl& w = *impl_;
  Clock::time_point oldest{};
  {
    std::lock_guard<std::mutex> lock(w.mu);
    if (w.durable.load() < w.taken) {
      oldest = w.taken_start;
    } else if (w.requested > w.taken) {
      oldest = w.handed_start;
    } else if (w.group_records > 0) {
      oldest = w.group_start;
    } else {
      return 0;
    }
  }
  return std::chrono::duration<double, std::milli>(now - oldest).count();
}

Status WalWriter::Rotate() {
  Impl& w = *impl_;
  DFC_RETURN_IF_ERROR(w.Failed());
  if (w.segment_size == 0) return Status::Ok();  // the current segment is already a new one
  return w.Roll();
}

Status WalWriter::DropThrough(std::uint64_t lsn) {
  Impl& w = *impl_;
  DFC_RETURN_IF_ERROR(w.Failed());
  // Segment i holds LSNs [first_i, first_{i+1}); the live segment is never dropped.
  std::size_t drop = 0;
  while (drop < w.closed.size()) {
    const std::uint64_t next_first =
        drop + 1 < w.closed.size() ? w.closed[drop + 1].first_lsn : w.first_lsn;
    if (next_first > lsn + 1) break;
    ++drop;
  }
  if (drop == 0) return Status::Ok();
  for (std::size_t i = 0; i < drop; ++i) {
    if (::unlink(w.closed[i].path.c_str()) != 0 && errno != ENOENT) {
      return Status::Error(Errno("cannot delete the write-ahead log segment", w.closed[i].path));
    }
    w.closed_bytes -= w.closed[i].bytes;
  }
  w.closed.erase(w.closed.begin(), w.closed.begin() + static_cast<std::ptrdiff_t>(drop));
  if (::fsync(w.dir_fd) != 0) {
    return Status::Error(Errno("cannot fsync the write-ahead log directory", w.options.dir));
  }
  return Status::Ok();
}

}  // namespace dfc::replay
