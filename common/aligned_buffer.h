// AlignedBuffer<T>: an owned, aligned, zero-initialised array that never reallocates. Alignment is
// 64 bytes (a cache line, an AVX-512 vector), and 2 MiB for buffers of 2 MiB or more: a huge-page
// boundary, which also satisfies O_DIRECT's block alignment for snapshot I/O straight from and into
// the buffer.
//
// Why not std::vector: training workspaces are sized once for the largest batch and then reused for
// every step, and on this project's VMs a first touch of a 4 KiB page costs 10-13 us
// (docs/performance.md, "Memory and page faults"). So the buffer asks for transparent huge pages on
// large allocations and touches every page at construction; no page is faulted inside a training
// step. Memory comes from the aligned global operator new, so allocation-counting tests see it.
//
// Thread-safety: none of its own; it is a plain array once constructed.
#pragma once

#include <sys/mman.h>

#include <cstddef>
#include <cstring>
#include <new>
#include <span>
#include <utility>

namespace dfc {

template <typename T>
class AlignedBuffer {
 public:
  static constexpr std::size_t kAlignment = 64;
  static constexpr std::size_t kLargeAlignment = std::size_t{2} << 20;

  AlignedBuffer() = default;
  explicit AlignedBuffer(std::size_t size) : size_(size) {
    if (size_ == 0) return;
    const std::size_t bytes = RoundUp(size_ * sizeof(T));
    data_ = static_cast<T*>(::operator new (bytes, std::align_val_t{AlignmentFor(size_)}));
    if (bytes >= kLargeAlignment) {
      // Advisory: a kernel without THP in madvise mode just ignores it.
      madvise(data_, bytes, MADV_HUGEPAGE);
    }
    std::memset(static_cast<void*>(data_), 0, bytes);  // first touch here, not in the hot loop
  }
  ~AlignedBuffer() { Release(); }

  AlignedBuffer(const AlignedBuffer&) = delete;
  AlignedBuffer& operator=(const AlignedBuffer&) = delete;
  AlignedBuffer(AlignedBuffer&& other) noexcept
      : data_(std::exchange(other.data_, nullptr)), size_(std::exchange(other.size_, 0)) {}
  AlignedBuffer& operator=(AlignedBuffer&& other) noexcept {
    if (this != &other) {
      Release();
      data_ = std::exchange(other.data_, nullptr);
      size_ = std::exchange(other.size_, 0);
    }
    return *this;
  }

  T* data() { return data_; }
  const T* data() const { return data_; }
  std::size_t size() const { return size_; }
  T& operator[](std::size_t i) { return data_[i]; }
  const T& operator[](std::size_t i) const { return data_[i]; }
  std::span<T> span() { return {data_, size_}; }
  std::span<const T> span() const { return {data_, size_}; }

 private:
  static std::size_t RoundUp(std::size_t bytes) {
    return (bytes + kAlignment - 1) / kAlignment * kAlignment;
  }
  static std::size_t AlignmentFor(std::size_t size) {
    return RoundUp(size * sizeof(T)) >= kLargeAlignment ? kLargeAlignment : kAlignment;
  }
  void Release() {
    if (data_ != nullptr) ::operator delete (data_, std::align_val_t{AlignmentFor(size_)});
    data_ = nullptr;
    size_ = 0;
  }

  T* data_ = nullptr;
  std::size_t size_ = 0;
};

}  // namespace dfc
