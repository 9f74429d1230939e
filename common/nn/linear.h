// Linear<T>: a dense layer y = x W + b, with W stored fan_in x fan_out row-major (Flax's kernel
// layout) and b of length fan_out, both as offsets into the owning network's ParamSet.
//
// It owns nothing: the parameters live in the ParamSet, activations in the caller's workspace.
// Shapes: x is rows x in, y and dy rows x out, dx rows x in, all row-major and contiguous.
// Thread-safety: const methods are safe to call concurrently; the GEMMs inside are multi-threaded.
#pragma once

#include <cstddef>

#include "common/nn/gemm.h"
#include "common/nn/param_set.h"

namespace dfc::nn {

template <typename T>
struct Linear {
  int in = 0;
  int out = 0;
  std::size_t w = 0;  // offset of W (in x out)
  std::size_t b = 0;  // offset of b (out)

  static Linear Reserve(ParamSet<T>& params, int in, int out) {
    Linear layer;
    layer.in = in;
    layer.out = out;
    layer.w = params.Reserve(static_cast<std::size_t>(in) * out);
    layer.b = params.Reserve(static_cast<std::size_t>(out));
    return layer;
  }

  // y = x W + b.
  void Forward(const ParamSet<T>& p, const T* x, int rows, T* y) const {
    Gemm<T>(Trans::kNo, Trans::kNo, rows, out, in, T(1), x, in, p.value(w), out, T(0), y, out,
            p.value(b));
  }
  // dW += x^T dy. (db is a column sum of dy, done by the caller's row-block pass.)
  void AccumulateWeightGrad(ParamSet<T>& p, const T* x, const T* dy, int rows) const {
    Gemm<T>(Trans::kYes, Trans::kNo, in, out, rows, T(1), x, in, dy, out, T(1), p.grad(w), out);
  }
  // dx = dy W^T.
  void InputGrad(const ParamSet<T>& p, const T* dy, int rows, T* dx) const {
    Gemm<T>(Trans::kNo, Trans::kYes, rows, in, out, T(1), dy, out, p.value(w), out, T(0), dx, in);
  }
};

}  // namespace dfc::nn
