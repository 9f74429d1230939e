// GeluTailRows's, StrassenTailRows's and GeluLayerNormRows's dispatch, and the portable paths of
// the first and last (gelu_tail.h; StrassenTailRows has none: IntegrateEuler runs classic there).
#include "common/nn/gelu_tail.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "common/check.h"
#include "common/nn/gelu.h"
#include "common/nn/layer_norm.h"

namespace dfc::nn {
namespace gelu_tail_internal {
namespace {

// LayerNorm's row statistics as the AVX-512 passes gather them: E[h^2] - E[h]^2, clamped at 0.
void RowStats(const float* h, int width, float* mean, float* rstd) {
  float sum = 0, sq = 0;
  for (int j = 0; j < width; ++j) {
    sum += h[j];
    sq += h[j] * h[j];
  }
  const float m = sum / static_cast<float>(width);
  const float var = std::max(0.0f, sq / static_cast<float>(width) - m * m);
  *mean = m;
  *rstd = 1.0f / std::sqrt(var + kLayerNormEps<float>);
}

}  // namespace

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
      RowStats(g, width, out.mean + i, out.rstd + i);
    }
    if (out.w_dot != nullptr) {
      float dot = 0;
      for (int j = 0; j < width; ++j) dot += g[j] * out.w_dot[j];
      out.dot[i] = dot;
    }
  }
}

void PortableLayerRows(int n, int width, const float* z, const GeluLayerNormOut& out) {
  for (int i = 0; i < n; ++i) {
    const std::size_t off = static_cast<std::size_t>(i) * width;
    float* h = out.h + off;
    GeluForward(z + off, width, h, out.dgelu != nullptr ? out.dgelu + off : nullptr);
    if (out.gamma == nullptr) continue;
    // Written out rather than layer_norm.h's Eigen expressions, which may round differently with
    // and without xhat: the same loop serves training and inference.
    float mean, rstd;
    RowStats(h, width, &mean, &rstd);
    if (out.rstd != nullptr) out.rstd[i] = rstd;
    float* xhat = out.xhat != nullptr ? out.xhat + off : nullptr;
    for (int j = 0; j < width; ++j) {
      const float xh = (h[j] - mean) * rstd;
      if (xhat != nullptr) xhat[j] = xh;
      h[j] = out.gamma[j] * xh + out.beta[j];
    }
  }
}

void PortableLayerBackRows(int n, int width, float* g, const GeluLayerNormGrad& in) {
  for (int i = 0; i < n; ++i) {
    const std::size_t off = static_cast<std::size_t>(i) * width;
    float* gi = g + off;
    if (in.gamma != nullptr) {
      LayerNormRowBackward(gi, in.xhat + off, in.rstd[i], in.gamma, width, gi, in.dgamma, in.dbeta);
    }
    GeluBackward(gi, in.dgelu + off, width, gi);
    if (in.db != nullptr) {
      for (int j = 0; j < width; ++j) in.db[j] += gi[j];
    }
  }
}

}  // namespace gelu_tail_internal

void GeluLayerNormBackwardRows(int n, int width, float* g, const GeluLayerNormGrad& in) {
  static const gelu_tail_internal::LayerBackRowsFn kAvx512 =
      gelu_tail_internal::Avx512LayerBackRows();
  if (kAvx512 != nullptr) {
    kAvx512(n, width, g, in);
  } else {
    gelu_tail_internal::PortableLayerBackRows(n, width, g, in);
  }
}

void GeluLayerNormRows(int n, int width, const float* z, const GeluLayerNormOut& out) {
  static const gelu_tail_internal::LayerRowsFn kAvx512 = gelu_tail_internal::Avx512LayerRows();
  if (kAvx512 != nullptr) {
    kAvx512(n, width, z, out);
  } else {
    gelu_tail_internal::PortableLayerRows(n, width, z, out);
  }
}

bool StrassenTailAvailable() { return gelu_tail_internal::Avx512StrassenRows() != nullptr; }

void StrassenTailRows(int n, int width, const StrassenTailIn& in, const StrassenTailOut& out) {
  static const gelu_tail_internal::StrassenRowsFn kAvx512 =
      gelu_tail_internal::Avx512StrassenRows();
  DFC_CHECK(kAvx512 != nullptr) << "StrassenTailRows needs AVX-512 (check StrassenTailAvailable)";
  DFC_CHECK(width % 32 == 0) << "StrassenTailRows of width " << width << " (needs halves of 16k)";
  kAvx512(n, width, in, out);
}

void GeluTailRows(int n, int width, const GeluTailIn& in, const GeluTailOut& out) {
  static const gelu_tail_internal::RowsFn kAvx512 = gelu_tail_internal::Avx512Rows();
  if (kAvx512 != nullptr) {
    kAvx512(n, width, in, out);
  } else {
    gelu_tail_internal::PortableRows(n, width, in, out);
  }
}

}  // namespace dfc::nn
