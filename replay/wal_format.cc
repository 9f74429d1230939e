#include "replay/wal_format.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "common/crc32.h"

namespace dfc::replay::wal_format {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the write-ahead log's records are little-endian and written with memcpy");

constexpr std::size_t kDigits = 20;
constexpr char kSuffix[] = ".seg";
// Offsets in the header (replay/wal.h's table).
constexpr std::size_t kLengthAt = 4, kCrcAt = 8, kKeyAt = 12, kActorAt = 12, kIncarnationAt = 16,
                      kSeqAt = 20, kLsnAt = 28, kReservedAt = 36;

template <typename T>
T Load(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}
template <typename T>
void Store(std::uint8_t* p, T v) {
  std::memcpy(p, &v, sizeof(T));
}

std::uint32_t RecordCrc(const std::uint8_t* header, const std::uint8_t* payload,
                        std::size_t bytes) {
  const std::uint32_t head = Crc32(header + kKeyAt, kWalHeaderBytes - kKeyAt);
  return Crc32Continue(head, payload, bytes);
}

enum class Check {
  kGood,
  kTorn,  // a record cut short by the end of the data (see ScanSegment)
  kBad,
};

// What the bytes at `pos` are; `length` gets the payload length of a good record.
Check CheckAt(const std::uint8_t* data, std::uint64_t size, std::uint64_t pos,
              std::uint32_t* length) {
  const std::uint64_t rest = size - pos;
  const std::uint64_t magic_bytes = std::min<std::uint64_t>(rest, 4);
  if (std::memcmp(data + pos, kWalMagic, magic_bytes) != 0) return Check::kBad;
  if (rest < kWalHeaderBytes) return Check::kTorn;
  const std::uint32_t p = Load<std::uint32_t>(data + pos + kLengthAt);
  // Bounded before it is used: a damaged length is damage, never an allocation or a wild read.
  if (p > kWalMaxPayloadBytes) return Check::kBad;
  const std::uint64_t end = kWalHeaderBytes + std::uint64_t{p};
  if (end > rest) return Check::kTorn;
  const std::uint8_t* header = data + pos;
  if (Load<std::uint32_t>(header + kCrcAt) != RecordCrc(header, header + kWalHeaderBytes, p)) {
    return end == rest ? Check::kTorn : Check::kBad;
  }
  *length = p;
  return Check::kGood;
}

bool AllZero(const std::uint8_t* p, std::uint64_t n) {
  for (std::uint64_t i = 0; i < n; ++i) {
    if (p[i] != 0) return false;
  }
  return true;
}

std::string Errno(const std::string& what, const std::string& path) {
  return what + " " + path + ": " + std::strerror(errno);
}

}  // namespace

std::string SegmentName(std::uint64_t first_lsn) {
  char name[kDigits + sizeof(kSuffix)];
  std::snprintf(name, sizeof(name), "%020llu%s", static_cast<unsigned long long>(first_lsn),
                kSuffix);
  return name;
}

bool ParseSegmentName(const std::string& name, std::uint64_t* first_lsn) {
  if (name.size() != kDigits + sizeof(kSuffix) - 1) return false;
  if (name.compare(kDigits, std::string::npos, kSuffix) != 0) return false;
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < kDigits; ++i) {
    const char c = name[i];
    if (c < '0' || c > '9') return false;
    const std::uint64_t digit = static_cast<std::uint64_t>(c - '0');
    if (v > (UINT64_MAX - digit) / 10) return false;  // 20 digits can exceed 2^64
    v = v * 10 + digit;
  }
  *first_lsn = v;
  return true;
}

StatusOr<std::vector<SegmentFile>> ListSegments(const std::string& dir) {
  namespace fs = std::filesystem;
  std::vector<SegmentFile> segments;
  std::error_code ec;
  if (!fs::exists(dir, ec)) return segments;
  fs::directory_iterator it(dir, ec), end;
  if (ec) return Status::Error("cannot list the write-ahead log " + dir + ": " + ec.message());
  for (; it != end; it.increment(ec)) {
    if (ec) break;
    const std::string name = it->path().filename().string();
    std::uint64_t first = 0;
    if (!ParseSegmentName(name, &first)) continue;
    if (!it->is_regular_file(ec)) continue;
    segments.push_back({name, it->path().string(), first});
  }
  if (ec) return Status::Error("cannot list the write-ahead log " + dir + ": " + ec.message());
  std::sort(segments.begin(), segments.end(),
            [](const SegmentFile& a, const SegmentFile& b) { return a.first_lsn < b.first_lsn; });
  return segments;
}

void EncodeHeader(const WalKey& key, std::uint64_t lsn, const std::uint8_t* payload,
                  std::size_t bytes, std::uint8_t* header) {
  std::memcpy(header, kWalMagic, 4);
  Store<std::uint32_t>(header + kLengthAt, static_cast<std::uint32_t>(bytes));
  Store<std::uint32_t>(header + kActorAt, key.actor_id);
  Store<std::uint32_t>(header + kIncarnationAt, key.incarnation);
  Store<std::uint64_t>(header + kSeqAt, key.seq);
  Store<std::uint64_t>(header + kLsnAt, lsn);
  Store<std::uint32_t>(header + kReservedAt, 0);
  Store<std::uint32_t>(header + kCrcAt, RecordCrc(header, payload, bytes));
}

Scan ScanSegment(const std::uint8_t* data, std::uint64_t size, bool last_segment,
                 const std::function<void(const Record&)>& on_record) {
  Scan scan;
  std::uint64_t pos = 0;
  while (pos < size) {
    std::uint32_t length = 0;
    const Check here = CheckAt(data, size, pos, &length);
    if (here == Check::kGood) {
      const std::uint8_t* h = data + pos;
      const Record r{.key = {.actor_id = Load<std::uint32_t>(h + kActorAt),
                             .incarnation = Load<std::uint32_t>(h + kIncarnationAt),
                             .seq = Load<std::uint64_t>(h + kSeqAt)},
                     .lsn = Load<std::uint64_t>(h + kLsnAt),
                     .offset = pos,
                     .payload = h + kWalHeaderBytes,
                     .bytes = length};
      on_record(r);
      ++scan.records;
      scan.last_lsn = r.lsn;
      pos += kWalHeaderBytes + length;
      scan.good_end = pos;
      continue;
    }
    // Resync: byte by byte (memchr for the magic's first byte) to the next magic whose record
    // checks, noting the first place that looks like a record cut short by the end.
    std::uint64_t next_good = size, first_torn = here == Check::kTorn ? pos : size;
    for (std::uint64_t q = pos + 1; q < size;) {
      const void* hit = std::memchr(data + q, kWalMagic[0], size - q);
      if (hit == nullptr) break;
      q = static_cast<std::uint64_t>(static_cast<const std::uint8_t*>(hit) - data);
      std::uint32_t ignored = 0;
      const Check c = CheckAt(data, size, q, &ignored);
      if (c == Check::kGood) {
        next_good = q;
        break;
      }
      if (c == Check::kTorn && first_torn == size) first_torn = q;
      ++q;
    }
    if (next_good < size) {
      scan.corrupt.push_back({.segment = "", .offset = pos, .bytes = next_good - pos});
      pos = next_good;
      continue;
    }
    // Nothing good after `pos`.
    if (last_segment && AllZero(data + pos, size - pos)) first_torn = pos;
    if (last_segment && first_torn < size) {
      if (first_torn > pos) {
        scan.corrupt.push_back({.segment = "", .offset = pos, .bytes = first_torn - pos});
      }
      scan.torn_tail = true;
      scan.torn_offset = first_torn;
    } else {
      scan.corrupt.push_back({.segment = "", .offset = pos, .bytes = size - pos});
    }
    break;
  }
  return scan;
}

StatusOr<Scan> ScanSegmentFile(const std::string& path, bool last_segment,
                               const std::function<void(const Record&)>& on_record) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return Status::Error(Errno("cannot open the write-ahead log segment", path));
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const Status s = Status::Error(Errno("cannot stat the write-ahead log segment", path));
    ::close(fd);
    return s;
  }
  const std::uint64_t size = static_cast<std::uint64_t>(st.st_size);
  if (size == 0) {
    ::close(fd);
    return ScanSegment(nullptr, 0, last_segment, on_record);
  }
  // Mapped, not read into a buffer: a segment of any size (a foreign multi-GB file included)
  // costs no allocation.
  void* map = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0);
  const int map_errno = errno;
  ::close(fd);
  if (map == MAP_FAILED) {
    errno = map_errno;
    return Status::Error(Errno("cannot map the write-ahead log segment", path));
  }
  ::madvise(map, size, MADV_SEQUENTIAL);
  Scan scan = ScanSegment(static_cast<const std::uint8_t*>(map), size, last_segment, on_record);
  ::munmap(map, size);
  return scan;
}

}  // namespace dfc::replay::wal_format
