// Adam<T>: optax.adam as FQL uses it (b1 0.9, b2 0.999, eps 1e-8 outside the square root, no
// weight decay, no clipping), over one flat parameter span:
//
//   t += 1;  m = b1 m + (1 - b1) g;  v = b2 v + (1 - b2) g^2
//   p -= lr * (m / (1 - b1^t)) / (sqrt(v / (1 - b2^t)) + eps)
//
// Owns the moment buffers m and v and the step counter t (one per optimizer: DFC's networks
// each have their own Adam at their own learning rate). Checkpoints save m, v and t.
// Thread-safety: none; Step uses OpenMP inside. Element-wise, so thread-count independent.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "common/aligned_buffer.h"

namespace dfc::nn {

struct AdamOptions {
  double learning_rate = 3e-4;
  double beta1 = 0.9;
  double beta2 = 0.999;
  double eps = 1e-8;
};

template <typename T>
class Adam {
 public:
  Adam(std::size_t size, AdamOptions options);

  // One update of params from grads (both of the size given at construction).
  void Step(std::span<T> params, std::span<const T> grads);

  std::int64_t step() const { return step_; }
  void set_step(std::int64_t step) { step_ = step; }  // restoring a checkpoint
  std::int64_t* mutable_step() { return &step_; }     // for checkpoint save / restore
  const AdamOptions& options() const { return options_; }
  std::span<T> first_moment() { return m_.span(); }
  std::span<T> second_moment() { return v_.span(); }
  std::span<const T> first_moment() const { return m_.span(); }
  std::span<const T> second_moment() const { return v_.span(); }

 private:
  AdamOptions options_;
  std::int64_t step_ = 0;
  AlignedBuffer<T> m_;
  AlignedBuffer<T> v_;
};

extern template class Adam<float>;
extern template class Adam<double>;

}  // namespace dfc::nn
