// Block-aligned file I/O for snapshots that bypasses the page cache (O_DIRECT) where the file
// system allows it, and falls back to ordinary buffered I/O where it does not (tmpfs, some network
// file systems).
//
// Why: on this project's VMs every page the guest has not touched before costs 10-13 us to fault in
// (docs/performance.md, "Memory and page faults"), and buffered writes of a large new file fault in
// the page cache for every 4 KiB: a 276 MB snapshot wrote at ~290 MB/s buffered the first times and
// ~1.2 GB/s with O_DIRECT (measured here). Direct reads likewise land straight in the table's
// pre-touched buffers.
//
// Offsets must be multiples of kBlock. Data whose address is kBlock-aligned moves directly; other
// data, and the tail of every write or read, go through a bounce buffer owned by the object. A
// write pads the bytes after `bytes` up to the next block boundary with zeros, so callers lay out
// their records at block-aligned offsets.
//
// Thread-safety: none; one object per file, used by one thread.
#pragma once

#include <cstdint>
#include <string>

#include "common/aligned_buffer.h"
#include "common/status.h"

namespace dfc::replay {

inline constexpr std::uint64_t kBlock = 4096;

class BlockFile {
 public:
  // Creates (truncates) `path` for writing.
  static StatusOr<BlockFile> Create(const std::string& path);
  // Opens `path` for reading.
  static StatusOr<BlockFile> Open(const std::string& path);

  BlockFile(BlockFile&& other) noexcept;
  BlockFile& operator=(BlockFile&&) = delete;
  BlockFile(const BlockFile&) = delete;
  ~BlockFile();

  Status WriteAt(const void* data, std::uint64_t bytes, std::uint64_t offset);
  Status ReadAt(void* data, std::uint64_t bytes, std::uint64_t offset);
  // fsync + close; the object is closed afterwards either way.
  Status SyncAndClose();

  std::uint64_t size() const { return size_; }  // file size at Open
  bool direct() const { return direct_; }

 private:
  BlockFile(std::string path, int fd, bool direct, std::uint64_t size);
  Status Fail(const std::string& what) const;
  bool DisableDirect();  // after the kernel refused an O_DIRECT transfer

  std::string path_;
  int fd_ = -1;
  bool direct_ = false;
  std::uint64_t size_ = 0;
  AlignedBuffer<char> bounce_;
};

}  // namespace dfc::replay
