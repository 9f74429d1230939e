// GeluTailRows's dispatch and its portable path (gelu_tail.h).
#include "common/nn/gelu_tail.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "common/nn/gelu.h"
#include "common/nn/layer_norm.h"

namespace dfc::nn {
namespace gelu_tail_internal {

void PortableRows(int n, int width, const GeluTailIn& in, const GeluTailOut& out) {
  for (int i = 0; i < n; ++i) {
    const float* a = in.acc + static_cast<std::size_t>(i) * in.ld;
    float* g = out.g + static_cast<std::size_t>(i) * width;
    switch (in.form) {
      case PreActivation::kFirst:
        for (int j = 0; j < width; ++j) g[j] = a[j] + in.t * in.wt[j];
        for (int d = 0; d < in.x_dim; ++d) {
          const float xd = in.x[static_cast<std::size_t>(i) * in.x_dim + d];
          const float* w = in.wx + static_cast<std::size_t>(d) * width;
          for (int j = 0; j < width; ++j) g[j] += xd * w[j];
        }
        break;
      case PreActivation::kPlain:
        for (int j = 0; j < width; ++j) g[j] = a[j];
        break;
      case PreActivation::kFolded: {
        const float m = in.mean_prev[i], r = in.rstd_prev[i];
        for (int j = 0; j < width; ++j) g[j] = r * (a[j] - m * in.c1[j]) + in.c2[j];
        break;
      }
    }
    GeluForward(g, width, g, static_cast<float*>(nullptr));
    if (out.mean != nullptr) {
      float sum = 0, sq = 0;
      for (int j = 0; j < width; ++j) {
        sum += g[j];
        sq += g[j] * g[j];
      }
      const float mean = sum / static_cast<float>(width);
      const float var = std::max(0.0f, sq / static_cast<float>(width) - mean * mean);
      out.mean[i] = mean;
      out.rstd[i] = 1.0f / std::sqrt(var + kLayerNormEps<float>);
    }
    if (out.w_dot != nullptr) {
      float dot = 0;
      for (int j = 0; j < width; ++j) dot += g[j] * out.w_dot[j];
      out.dot[i] = dot;
    }
  }
}

}  // namespace gelu_tail_internal

void GeluTailRows(int n, int width, const GeluTailIn& in, const GeluTailOut& out) {
  static const gelu_tail_internal::RowsFn kAvx512 = gelu_tail_internal::Avx512Rows();
  if (kAvx512 != nullptr) {
    kAvx512(n, width, in, out);
  } else {
    gelu_tail_internal::PortableRows(n, width, in, out);
  }
}

}  // namespace dfc::nn
