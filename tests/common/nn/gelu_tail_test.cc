// GeluTailRows (the fused ODE's element-wise pass) against a double-precision reference of what it
// promises: each pre-activation form, GELU by the tanh formula, LayerNorm's mean and rstd, the dot
// product; every kernel set's path this CPU has; NaN propagates; in place over its input. And
// GeluLayerNormRows (the training forward's pass) with its caches, and its backward.
#include "common/nn/gelu_tail.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "common/nn/gemm_bf16.h"
#include "common/nn/isa.h"
#include "common/rng.h"

namespace dfc::nn {
namespace {

double GeluRef(double x) {
  return 0.5 * x * (1.0 + std::tanh(std::sqrt(2.0 / M_PI) * (x + 0.044715 * x * x * x)));
}

std::vector<float> Random(Rng& rng, std::size_t n, double scale) {
  std::vector<float> v(n);
  for (auto& x : v) x = static_cast<float>(scale * rng.Normal());
  return v;
}

using RowsFn = gelu_tail_internal::RowsFn;

// Each kernel set this CPU has, by name, with one of its passes.
template <typename Fn>
std::vector<std::pair<const char*, Fn>> SetPaths(Fn gelu_tail_internal::TailKernels::*member) {
  std::vector<std::pair<const char*, Fn>> paths;
  for (const KernelIsa isa : CpuIsas()) {
    paths.emplace_back(KernelIsaName(isa), gelu_tail_internal::TailKernelsFor(isa).*member);
  }
  return paths;
}

std::vector<std::pair<const char*, RowsFn>> Paths() {
  return SetPaths(&gelu_tail_internal::TailKernels::rows);
}

TEST(GeluTailTest, EachFormMatchesTheDoubleReference) {
  const int n = 7, x_dim = 3;
  for (const int width : {5, 16, 67, 512}) {
    Rng rng(40 + width);
    const auto acc = Random(rng, n * width, 2.0), x = Random(rng, n * x_dim, 1.0);
    const auto wx = Random(rng, x_dim * width, 0.5), wt = Random(rng, width, 0.5);
    const auto c1 = Random(rng, width, 0.3), c2 = Random(rng, width, 0.3);
    const auto w_dot = Random(rng, width, 0.1);
    std::vector<float> mean_prev(n), rstd_prev(n);
    for (int i = 0; i < n; ++i) {
      mean_prev[i] = static_cast<float>(0.3 * rng.Normal());
      rstd_prev[i] = static_cast<float>(0.5 + rng.UniformDouble());
    }
    for (const PreActivation form :
         {PreActivation::kFirst, PreActivation::kPlain, PreActivation::kFolded}) {
      GeluTailIn in{.form = form,
                    .acc = acc.data(),
                    .ld = width,
                    .x = x.data(),
                    .x_dim = x_dim,
                    .wx = wx.data(),
                    .wt = wt.data(),
                    .t = 0.3f,
                    .mean_prev = mean_prev.data(),
                    .rstd_prev = rstd_prev.data(),
                    .c1 = c1.data(),
                    .c2 = c2.data()};
      for (const auto& [name, rows] : Paths()) {
        std::vector<float> g(n * width), mean(n), rstd(n), dot(n);
        rows(n, width, in,
             {.g = g.data(),
              .mean = mean.data(),
              .rstd = rstd.data(),
              .w_dot = w_dot.data(),
              .dot = dot.data()});
        for (int i = 0; i < n; ++i) {
          double sum = 0, sq = 0, d = 0;
          for (int j = 0; j < width; ++j) {
            const double a = acc[i * width + j];
            double z = a;
            if (form == PreActivation::kFirst) {
              z = a + 0.3 * wt[j];
              for (int q = 0; q < x_dim; ++q) z += double(x[i * x_dim + q]) * wx[q * width + j];
            } else if (form == PreActivation::kFolded) {
              z = double(rstd_prev[i]) * (a - double(mean_prev[i]) * c1[j]) + c2[j];
            }
            const double want = GeluRef(z);
            ASSERT_NEAR(g[i * width + j], want, 2e-6 * (1 + std::abs(z)))
                << name << " width " << width << " form " << int(form) << " at " << i << "," << j;
            sum += want;
            sq += want * want;
            d += want * w_dot[j];
          }
          const double m = sum / width, var = std::max(0.0, sq / width - m * m);
          EXPECT_NEAR(mean[i], m, 1e-5 * (1 + std::abs(m))) << name;
          EXPECT_NEAR(rstd[i], 1.0 / std::sqrt(var + 1e-6), 1e-4 / std::sqrt(var + 1e-6)) << name;
          EXPECT_NEAR(dot[i], d, 1e-5 * (1 + std::abs(d))) << name;
        }
      }
    }
  }
}

// The bf16 output (GeluTailOut::g16, for the bf16 inference path): on every set and form, exactly
// FloatToBf16 of the float pass's g (the same set's arithmetic), the pad column of an odd width 0,
// and the statistics and dot taken from the rounded values. Tolerance of the statistics: the float
// sum over the row, ~1e-6 of mean |g| here; the unrounded g's mean differs from the rounded one's
// by ~2^-9 |g| / sqrt(width) (~2e-5 of mean |g| at 512), which the bound tells apart.
TEST(GeluTailTest, Bf16OutputIsTheRoundedGAndItsStatistics) {
  const int n = 6, x_dim = 2;
  for (const int width : {5, 16, 67, 512}) {
    const int ld16 = (width + 1) / 2 * 2;
    Rng rng(140 + width);
    const auto acc = Random(rng, n * width, 2.0), x = Random(rng, n * x_dim, 1.0);
    const auto wx = Random(rng, x_dim * width, 0.5), wt = Random(rng, width, 0.5);
    const auto c1 = Random(rng, width, 0.3), c2 = Random(rng, width, 0.3);
    const auto w_dot = Random(rng, width, 0.1);
    std::vector<float> mean_prev(n), rstd_prev(n);
    for (int i = 0; i < n; ++i) {
      mean_prev[i] = static_cast<float>(0.3 * rng.Normal());
      rstd_prev[i] = static_cast<float>(0.5 + rng.UniformDouble());
    }
    for (const PreActivation form :
         {PreActivation::kFirst, PreActivation::kPlain, PreActivation::kFolded}) {
      const GeluTailIn in{.form = form,
                          .acc = acc.data(),
                          .ld = width,
                          .x = x.data(),
                          .x_dim = x_dim,
                          .wx = wx.data(),
                          .wt = wt.data(),
                          .t = 0.7f,
                          .mean_prev = mean_prev.data(),
                          .rstd_prev = rstd_prev.data(),
                          .c1 = c1.data(),
                          .c2 = c2.data()};
      for (const auto& [name, rows] : Paths()) {
        std::vector<float> g(n * width);
        rows(n, width, in, {.g = g.data()});
        std::vector<Bf16> g16(n * ld16, 0xFFFF);
        std::vector<float> mean(n), rstd(n), dot(n);
        rows(n, width, in,
             {.g16 = g16.data(),
              .ld16 = ld16,
              .mean = mean.data(),
              .rstd = rstd.data(),
              .w_dot = w_dot.data(),
              .dot = dot.data()});
        for (int i = 0; i < n; ++i) {
          double sum = 0, sq = 0, d = 0, abs_sum = 0, abs_dot = 0;
          for (int j = 0; j < width; ++j) {
            ASSERT_EQ(g16[i * ld16 + j], FloatToBf16(g[i * width + j]))
                << name << " width " << width << " form " << int(form) << " at " << i << "," << j;
            const double r = Bf16ToFloat(g16[i * ld16 + j]);
            sum += r;
            sq += r * r;
            d += r * w_dot[j];
            abs_sum += std::abs(r);
            abs_dot += std::abs(r * w_dot[j]);
          }
          if (ld16 > width) {
            EXPECT_EQ(g16[i * ld16 + width], 0) << name << " pad column";
          }
          const double m = sum / width, var = std::max(0.0, sq / width - m * m);
          EXPECT_NEAR(mean[i], m, 2e-6 * abs_sum / width) << name << " width " << width;
          EXPECT_NEAR(rstd[i], 1.0 / std::sqrt(var + 1e-6), 2e-5 / std::sqrt(var + 1e-6)) << name;
          EXPECT_NEAR(dot[i], d, 2e-6 * abs_dot) << name;
        }
      }
    }
  }
}

TEST(GeluTailTest, InPlaceExtremesAndNaN) {
  const int width = 40;
  std::vector<float> z(width);
  for (int j = 0; j < width; ++j) z[j] = -60.0f + 3.0f * j;  // deep into both saturations
  z[7] = std::numeric_limits<float>::quiet_NaN();
  for (const auto& [name, rows] : Paths()) {
    std::vector<float> g = z;
    rows(1, width, {.form = PreActivation::kPlain, .acc = g.data(), .ld = width}, {.g = g.data()});
    for (int j = 0; j < width; ++j) {
      if (j == 7) {
        EXPECT_TRUE(std::isnan(g[j])) << name;
        continue;
      }
      ASSERT_TRUE(std::isfinite(g[j])) << name << " at z=" << z[j];
      EXPECT_NEAR(g[j], GeluRef(z[j]), 2e-6 * (1 + std::abs(z[j]))) << name << " at z=" << z[j];
    }
  }
}

// StrassenTailRows against its formulas in double: C from the seven products (kFolded) or the
// first layer's form (kFirst), LayerNorm's fold, GELU, every row's mean / rstd / dot, and the
// seven operands of the next layer, with an odd row count (the last top row has no partner: its
// partner counts as zeros in the operands).
TEST(GeluTailTest, StrassenTailMatchesItsFormulas) {
  for (const auto& [set, strassen_rows] :
       SetPaths(&gelu_tail_internal::TailKernels::strassen_rows)) {
    SCOPED_TRACE(set);
    const int n = 7, h = 4, width = 64, w2 = 32;
    Rng rng(93);
    std::vector<std::vector<float>> m(7);
    for (auto& v : m) v = Random(rng, h * w2, 0.7);
    const auto base = Random(rng, n * width, 1.5), x = Random(rng, n, 1.0);
    const auto wx = Random(rng, width, 0.5), wt = Random(rng, width, 0.5);
    const auto c1 = Random(rng, width, 0.3), c2 = Random(rng, width, 0.3);
    const auto w_dot = Random(rng, width, 0.2);
    std::vector<float> mean_prev(n), rstd_prev(n);
    for (int i = 0; i < n; ++i) {
      mean_prev[i] = static_cast<float>(0.3 * rng.Normal());
      rstd_prev[i] = static_cast<float>(0.5 + rng.UniformDouble());
    }
    for (const PreActivation form : {PreActivation::kFirst, PreActivation::kFolded}) {
      StrassenTailIn in;
      in.rows = {.form = form,
                 .acc = base.data(),
                 .ld = width,
                 .x = x.data(),
                 .x_dim = 1,
                 .wx = wx.data(),
                 .wt = wt.data(),
                 .t = 0.4f,
                 .mean_prev = mean_prev.data(),
                 .rstd_prev = rstd_prev.data(),
                 .c1 = c1.data(),
                 .c2 = c2.data()};
      for (int q = 0; q < 7; ++q) in.m[q] = m[q].data();
      std::vector<std::vector<float>> ops(7, std::vector<float>(h * w2, -9.0f));
      std::vector<float> mean(n), rstd(n), dot(n);
      StrassenTailOut out{
          .mean = mean.data(), .rstd = rstd.data(), .w_dot = w_dot.data(), .dot = dot.data()};
      for (int q = 0; q < 7; ++q) out.operands[q] = ops[q].data();
      strassen_rows(n, width, in, out);
      std::vector<double> g(static_cast<std::size_t>(2 * h) * width, 0.0);  // rows 0..2h-1
      for (int i = 0; i < n; ++i) {
        const int r = i % h, top = i < h;
        for (int j = 0; j < width; ++j) {
          const int c = j % w2, left = j < w2;
          double z;
          if (form == PreActivation::kFirst) {
            z = base[i * width + j] + double(x[i]) * wx[j] + 0.4 * wt[j];
          } else {
            auto M = [&](int q) { return double(m[q - 1][r * w2 + c]); };
            const double cc = top ? (left ? M(1) + M(4) - M(5) + M(7) : M(3) + M(5))
                                  : (left ? M(2) + M(4) : M(1) - M(2) + M(3) + M(6));
            z = rstd_prev[i] * (cc - mean_prev[i] * c1[j]) + c2[j];
          }
          g[i * width + j] = GeluRef(z);
        }
        double sum = 0, d = 0;
        for (int j = 0; j < width; ++j) {
          sum += g[i * width + j];
          d += g[i * width + j] * w_dot[j];
        }
        const double mu = sum / width;
        double var = 0;
        for (int j = 0; j < width; ++j) var += (g[i * width + j] - mu) * (g[i * width + j] - mu);
        const double want_rstd = 1.0 / std::sqrt(var / width + 1e-6);
        EXPECT_NEAR(mean[i], mu, 1e-5) << "row " << i;
        EXPECT_NEAR(rstd[i], want_rstd, 1e-4 * want_rstd) << "row " << i;
        EXPECT_NEAR(dot[i], d, 1e-5 * (1 + std::abs(d))) << "row " << i;
      }
      for (int i = 0; i < h; ++i) {
        for (int c = 0; c < w2; ++c) {
          auto G = [&](int row, int col) { return g[(row * h + i) * width + col * w2 + c]; };
          const double want[7] = {G(0, 0),           G(1, 1),           G(0, 0) + G(1, 1),
                                  G(1, 0) + G(1, 1), G(0, 0) + G(0, 1), G(1, 0) - G(0, 0),
                                  G(0, 1) - G(1, 1)};
          for (int o = 0; o < 7; ++o) {
            ASSERT_NEAR(ops[o][i * w2 + c], want[o], 2e-5 * (1 + std::abs(want[o])))
                << "operand " << o << " at " << i << "," << c
                << (i + h >= n ? " (no partner)" : "");
          }
        }
      }
    }
  }
}

double GeluDerivativeRef(double x) {
  const double c = std::sqrt(2.0 / M_PI), t = std::tanh(c * (x + 0.044715 * x * x * x));
  return 0.5 * (1 + t) + 0.5 * x * (1 - t * t) * c * (1 + 3 * 0.044715 * x * x);
}

using LayerRowsFn = gelu_tail_internal::LayerRowsFn;

std::vector<std::pair<const char*, LayerRowsFn>> LayerPaths() {
  return SetPaths(&gelu_tail_internal::TailKernels::layer_rows);
}

// The row loops take four full vectors at a time with their operations interleaved, and a
// single vector otherwise (rows narrower than 64 columns, the rest of a row): the two must give
// the same bits per value. The same 64 values as one row of 64 (four at once) and as four rows
// of 16 (one at a time), for the ODE's pass and the training forward's.
TEST(GeluTailTest, FourVectorsAtOnceGiveTheOneVectorBits) {
  Rng rng(91);
  const auto z = Random(rng, 64, 3.0);
  for (const auto& [name, rows] : Paths()) {
    std::vector<float> wide(64), narrow(64);
    rows(1, 64, {.form = PreActivation::kPlain, .acc = z.data(), .ld = 64}, {.g = wide.data()});
    rows(4, 16, {.form = PreActivation::kPlain, .acc = z.data(), .ld = 16}, {.g = narrow.data()});
    EXPECT_TRUE(wide == narrow) << name;
  }
  for (const auto& [name, rows] : LayerPaths()) {
    std::vector<float> wide(64), narrow(64), dwide(64), dnarrow(64);
    rows(1, 64, z.data(), {.h = wide.data(), .dgelu = dwide.data()});
    rows(4, 16, z.data(), {.h = narrow.data(), .dgelu = dnarrow.data()});
    EXPECT_TRUE(wide == narrow) << name;
    EXPECT_TRUE(dwide == dnarrow) << name;
  }
}

// GeluLayerNormRows, the training forward's pass: h, gelu'(z) over z, xhat and rstd against the
// double formulas, with and without LayerNorm, for widths with and without a ragged last vector;
// then the inference form (in place, no caches) must give the training form's h bit for bit.
TEST(GeluLayerNormRowsTest, TrainingCachesMatchTheDoubleReference) {
  const int n = 5;
  for (const int width : {5, 16, 67, 512}) {
    Rng rng(70 + width);
    const auto z = Random(rng, n * width, 2.5);
    const auto gamma = Random(rng, width, 1.0), beta = Random(rng, width, 0.5);
    for (const bool ln : {false, true}) {
      for (const auto& [name, rows] : LayerPaths()) {
        std::vector<float> zd = z, h(n * width), xhat(n * width), rstd(n);
        rows(n, width, zd.data(),
             {.h = h.data(),
              .dgelu = zd.data(),  // over z, as Mlp's forward caches it
              .gamma = ln ? gamma.data() : nullptr,
              .beta = ln ? beta.data() : nullptr,
              .xhat = ln ? xhat.data() : nullptr,
              .rstd = ln ? rstd.data() : nullptr});
        for (int i = 0; i < n; ++i) {
          std::vector<double> g(width);
          double sum = 0;
          for (int j = 0; j < width; ++j) {
            const double x = z[i * width + j];
            g[j] = GeluRef(x);
            sum += g[j];
            ASSERT_NEAR(zd[i * width + j], GeluDerivativeRef(x), 4e-6 * (1 + x * x))
                << name << " width " << width << " at " << i << "," << j << " z=" << x;
          }
          const double mean = sum / width;
          double var = 0;  // two-pass in double: the float path's E[h^2] - E[h]^2 must agree
          for (double v : g) var += (v - mean) * (v - mean) / width;
          const double r = 1.0 / std::sqrt(var + 1e-6);
          if (ln) {
            EXPECT_NEAR(rstd[i], r, 1e-5 * r) << name;
          }
          for (int j = 0; j < width; ++j) {
            const double xh = (g[j] - mean) * r;
            const double want = ln ? gamma[j] * xh + beta[j] : g[j];
            ASSERT_NEAR(h[i * width + j], want, 1e-5 * (1 + std::abs(want)))
                << name << " width " << width << " ln " << ln << " at " << i << "," << j;
            if (ln) {
              ASSERT_NEAR(xhat[i * width + j], xh, 1e-5 * (1 + std::abs(xh))) << name;
            }
          }
        }
        std::vector<float> inplace = z;
        rows(n, width, inplace.data(),
             {.h = inplace.data(),
              .gamma = ln ? gamma.data() : nullptr,
              .beta = ln ? beta.data() : nullptr});
        EXPECT_TRUE(inplace == h) << name << " width " << width << " ln " << ln;
      }
    }
  }
}

using LayerBackRowsFn = gelu_tail_internal::LayerBackRowsFn;

// GeluLayerNormBackwardRows against LayerNorm's and GELU's backward in double: dL/dz in place,
// and the accumulated db, dgamma and dbeta (added onto nonzero partial rows), with and without
// LayerNorm, for ragged widths, both paths.
TEST(GeluLayerNormRowsTest, BackwardMatchesTheDoubleReference) {
  const int n = 4;
  const auto paths = SetPaths(&gelu_tail_internal::TailKernels::layer_back_rows);
  for (const int width : {5, 16, 67, 512}) {
    Rng rng(90 + width);
    const auto dy = Random(rng, n * width, 1.0), xhat = Random(rng, n * width, 1.0);
    const auto dgelu = Random(rng, n * width, 0.6), gamma = Random(rng, width, 1.0);
    const auto acc0 = Random(rng, 3 * width, 0.1);
    std::vector<float> rstd(n);
    for (int i = 0; i < n; ++i) rstd[i] = static_cast<float>(0.5 + rng.UniformDouble());
    for (const bool ln : {false, true}) {
      for (const auto& [name, rows] : paths) {
        std::vector<float> g = dy, acc = acc0;
        rows(n, width, g.data(),
             {.dgelu = dgelu.data(),
              .gamma = ln ? gamma.data() : nullptr,
              .xhat = ln ? xhat.data() : nullptr,
              .rstd = ln ? rstd.data() : nullptr,
              .db = acc.data(),
              .dgamma = acc.data() + width,
              .dbeta = acc.data() + 2 * width});
        std::vector<double> want_acc(acc0.begin(), acc0.end());
        for (int i = 0; i < n; ++i) {
          const int o = i * width;
          double mg = 0, mgx = 0;
          for (int j = 0; j < width; ++j) {
            mg += double(dy[o + j]) * gamma[j] / width;
            mgx += double(dy[o + j]) * gamma[j] * xhat[o + j] / width;
          }
          for (int j = 0; j < width; ++j) {
            const double d = dy[o + j];
            const double dx = ln ? rstd[i] * (d * gamma[j] - mg - double(xhat[o + j]) * mgx) : d;
            const double dz = dx * dgelu[o + j];
            ASSERT_NEAR(g[o + j], dz, 1e-5 * (1 + std::abs(dz)))
                << name << " width " << width << " ln " << ln << " at " << i << "," << j;
            want_acc[j] += dz;
            if (ln) {
              want_acc[width + j] += d * xhat[o + j];
              want_acc[2 * width + j] += d;
            }
          }
        }
        for (int j = 0; j < 3 * width; ++j) {
          EXPECT_NEAR(acc[j], want_acc[j], 1e-5 * (1 + std::abs(want_acc[j])))
              << name << " width " << width << " ln " << ln << " accumulator " << j;
        }
      }
    }
  }
}

// GeluLayerNormRows's bf16 output (h16, Infer's bf16 path): on every set, with and without
// LayerNorm, exactly FloatToBf16 of the float pass's layer output (same set), the pad column 0.
TEST(GeluLayerNormRowsTest, Bf16OutputIsTheRoundedLayerOutput) {
  const int n = 5;
  for (const int width : {5, 16, 67, 512}) {
    const int ld16 = (width + 1) / 2 * 2;
    Rng rng(170 + width);
    const auto z = Random(rng, n * width, 2.5);
    const auto gamma = Random(rng, width, 1.0), beta = Random(rng, width, 0.5);
    for (const bool ln : {false, true}) {
      for (const auto& [name, rows] : LayerPaths()) {
        std::vector<float> h(n * width), h2(n * width);
        rows(n, width, z.data(),
             {.h = h.data(),
              .gamma = ln ? gamma.data() : nullptr,
              .beta = ln ? beta.data() : nullptr});
        std::vector<Bf16> h16(n * ld16, 0xFFFF);
        rows(n, width, z.data(),
             {.h = h2.data(),
              .h16 = h16.data(),
              .ld16 = ld16,
              .gamma = ln ? gamma.data() : nullptr,
              .beta = ln ? beta.data() : nullptr});
        for (int i = 0; i < n; ++i) {
          for (int j = 0; j < width; ++j) {
            ASSERT_EQ(h16[i * ld16 + j], FloatToBf16(h[i * width + j]))
                << name << " width " << width << " ln " << ln << " at " << i << "," << j;
          }
          if (ld16 > width) {
            EXPECT_EQ(h16[i * ld16 + width], 0) << name << " pad column";
          }
        }
      }
    }
  }
}

}  // namespace
}  // namespace dfc::nn
