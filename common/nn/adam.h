// Adam<T>: optax.adam as FQL uses it (b1 0.9, b2 0.999, eps 1e-8 outside the square root, no
// weight decay, no clipping), over one flat parameter span:
//
//   t += 1;  m = b1 m + (1 - b1) g;  v = b2 v + (1 - b2) g^2
//   p -= lr * (m / (1 - b1^t)) / (sqrt(v / (1 - b2^t)) + eps)
//
// Owns the moment buffers m and v and the step counter t (one per optimizer: DFC's networks
// each have their own Adam at their own learning rate). Checkpoints save m, v and t.
//
// An agent's step updates its networks one after another, and a later network's loss may turn
// out non-finite after earlier ones have stepped (docs/architecture.md, "A failed step changes
// nothing"). So Adam also owns an undo copy of what one step overwrites — the parameters, m, v
// and t as they were — allocated at construction: TryStep writes it in the same pass as the update
// (the extra cost is three stores per element) and checks the gradients; Undo puts it back bit for
// bit, Commit drops it.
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

  // Step, bitwise the same update, that can be taken back: params, m, v and t as they were go to
  // the undo copy first, and the step stays pending until Commit or Undo. Returns false when a
  // gradient is NaN or infinite (or so large that v overflows; the new v is what is checked, which
  // is non-finite exactly then); the update is written anyway, for the caller to Undo.
  bool TryStep(std::span<T> params, std::span<const T> grads);
  // Restores params (the span of the pending TryStep), m, v and t bitwise if a TryStep is pending;
  // does nothing otherwise (a network the failed step never reached).
  void Undo(std::span<T> params);
  // Keeps the pending step: a later Undo does nothing.
  void Commit() { pending_ = false; }
  bool pending() const { return pending_; }

  std::int64_t step() const { return step_; }
  void set_step(std::int64_t step) { step_ = step; }  // restoring a checkpoint
  std::int64_t* mutable_step() { return &step_; }     // for checkpoint save / restore
  const AdamOptions& options() const { return options_; }
  std::span<T> first_moment() { return m_.span(); }
  std::span<T> second_moment() { return v_.span(); }
  std::span<const T> first_moment() const { return m_.span(); }
  std::span<const T> second_moment() const { return v_.span(); }

 private:
  // The update's per-step scalars and the loop over params; Save: TryStep's undo copy and check.
  template <bool kSave>
  bool Update(std::span<T> params, std::span<const T> grads);

  AdamOptions options_;
  std::int64_t step_ = 0;
  AlignedBuffer<T> m_;
  AlignedBuffer<T> v_;
  // The undo copy: the values before the pending TryStep.
  bool pending_ = false;
  std::int64_t saved_step_ = 0;
  AlignedBuffer<T> saved_params_;
  AlignedBuffer<T> saved_m_;
  AlignedBuffer<T> saved_v_;
};

extern template class Adam<float>;
extern template class Adam<double>;

}  // namespace dfc::nn
