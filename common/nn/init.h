// Parameter initialisers, as Flax's defaults that FQL uses: Glorot (Xavier) uniform kernels —
// variance_scaling(1.0, "fan_avg", "uniform"), i.e. U(-l, l) with l = sqrt(6 / (fan_in + fan_out))
// — and zero biases. Seeded through dfc::Rng, so a seed gives the same weights on every platform
// and in both float and double builds.
#pragma once

#include <cmath>

#include "common/rng.h"

namespace dfc::nn {

// Fills the fan_in x fan_out kernel w (row-major) in row-major order.
template <typename T>
void GlorotUniform(Rng& rng, int fan_in, int fan_out, T* w) {
  const double limit = std::sqrt(6.0 / static_cast<double>(fan_in + fan_out));
  for (long i = 0; i < static_cast<long>(fan_in) * fan_out; ++i) {
    w[i] = static_cast<T>(rng.Uniform(-limit, limit));
  }
}

}  // namespace dfc::nn
