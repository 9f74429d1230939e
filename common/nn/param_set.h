// ParamSet<T>: one network's parameters in a single flat buffer, and its gradients in a parallel
// buffer of the same layout.
//
// Why flat: Adam, Polyak averaging, checkpoints and weight messages each touch every parameter, and
// with one span they are one loop or one memcpy instead of a walk over layers. Layers see their
// weights through views (raw pointers at fixed offsets): the buffers never move after Allocate(),
// even when the ParamSet itself is moved, so views stay valid for the ParamSet's lifetime.
//
// Each block starts on a 64-byte boundary (16 floats); the few padding elements between blocks are
// zero in both buffers and stay zero under Adam and Polyak (a zero gradient gives a zero update).
//
// Usage: Reserve() every block, Allocate() once, then value(offset) / grad(offset).
// Thread-safety: none; the training step owns it.
#pragma once

#include <cstddef>
#include <cstring>
#include <span>

#include "common/aligned_buffer.h"

namespace dfc::nn {

template <typename T>
class ParamSet {
 public:
  static constexpr std::size_t kBlockAlign = 64 / sizeof(T) > 0 ? 64 / sizeof(T) : 1;

  // Reserves n elements and returns their offset. Only before Allocate().
  std::size_t Reserve(std::size_t n) {
    const std::size_t offset = size_;
    size_ += (n + kBlockAlign - 1) / kBlockAlign * kBlockAlign;
    return offset;
  }
  // Allocates both buffers, zero-filled.
  void Allocate() {
    values_ = AlignedBuffer<T>(size_);
    grads_ = AlignedBuffer<T>(size_);
  }

  T* value(std::size_t offset) { return values_.data() + offset; }
  const T* value(std::size_t offset) const { return values_.data() + offset; }
  T* grad(std::size_t offset) { return grads_.data() + offset; }
  const T* grad(std::size_t offset) const { return grads_.data() + offset; }

  std::span<T> values() { return values_.span(); }
  std::span<const T> values() const { return values_.span(); }
  std::span<T> grads() { return grads_.span(); }
  std::span<const T> grads() const { return grads_.span(); }
  std::size_t size() const { return size_; }

  void ZeroGrad() { std::memset(static_cast<void*>(grads_.data()), 0, size_ * sizeof(T)); }

 private:
  std::size_t size_ = 0;
  AlignedBuffer<T> values_;
  AlignedBuffer<T> grads_;
};

}  // namespace dfc::nn
