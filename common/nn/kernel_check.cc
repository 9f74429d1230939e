#include "common/nn/kernel_check.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>

#include "common/nn/gemm.h"
#include "common/nn/gemm_bf16.h"
#include "common/nn/matmul_precision.h"
#include "common/nn/mlp.h"
#include "common/rng.h"

namespace dfc::nn {
namespace {

std::vector<float> Normal(std::uint64_t seed, std::size_t n, double scale = 1.0) {
  Rng rng(seed);
  std::vector<float> v(n);
  for (auto& x : v) x = static_cast<float>(scale * rng.Normal());
  return v;
}

// The GEMM checks' shapes and scalings (CheckGemm, CheckBf16Gemm).
struct Shape {
  int m, n, k;
};
constexpr Shape kShapes[] = {{3, 5, 7}, {4, 100, 20}, {15, 33, 65}, {29, 17, 300}, {30, 70, 40}};
struct Scaling {
  float alpha, beta;
  bool bias;
};
constexpr Scaling kScalings[] = {{1.0f, 0.0f, false}, {-1.5f, 0.25f, true}};

// Sgemm with op(A), op(B) = (ta, tb) over shapes with partial micro-tiles, the few-row kernel
// (m <= 4) and more than one k block (k = 300 > KC), with padded leading dimensions; once with
// beta 0 on a C of NaNs (beta 0 must not read C), once with beta, alpha and a bias.
KernelCheck CheckGemm(Trans ta, Trans tb) {
  WorstError worst;
  std::uint64_t seed = 100;
  for (const Shape& s : kShapes) {
    for (const Scaling& sc : kScalings) {
      const int lda = (ta == Trans::kNo ? s.k : s.m) + 3;
      const int ldb = (tb == Trans::kNo ? s.n : s.k) + 5;
      const int ldc = s.n + 2;
      const int a_rows = ta == Trans::kNo ? s.m : s.k;
      const int b_rows = tb == Trans::kNo ? s.k : s.n;
      const auto a = Normal(seed++, static_cast<std::size_t>(a_rows) * lda);
      const auto b = Normal(seed++, static_cast<std::size_t>(b_rows) * ldb);
      const auto bias = Normal(seed++, s.n);
      const auto c0 = Normal(seed++, static_cast<std::size_t>(s.m) * ldc);
      std::vector<float> c = c0;
      if (sc.beta == 0.0f) std::fill(c.begin(), c.end(), std::numeric_limits<float>::quiet_NaN());
      Sgemm(ta, tb, s.m, s.n, s.k, sc.alpha, a.data(), lda, b.data(), ldb, sc.beta, c.data(), ldc,
            sc.bias ? bias.data() : nullptr);
      const std::vector<double> ad(a.begin(), a.end()), bd(b.begin(), b.end()),
          biasd(bias.begin(), bias.end());
      std::vector<double> cd(c0.begin(), c0.end());
      GemmReference<double>(ta, tb, s.m, s.n, s.k, sc.alpha, ad.data(), lda, bd.data(), ldb,
                            sc.beta, cd.data(), ldc, sc.bias ? biasd.data() : nullptr);
      // float32 rounding of a length-k dot product of N(0,1) terms (gemm_test.cc's bound).
      const double tol = 1e-5 * std::sqrt(static_cast<double>(s.k)) * (1.0 + std::sqrt(s.k));
      for (int i = 0; i < s.m; ++i) {
        for (int j = 0; j < s.n; ++j) worst.Add(c[i * ldc + j], cd[i * ldc + j], tol);
      }
    }
  }
  std::string name = "gemm ";
  name += ta == Trans::kNo ? 'N' : 'T';
  name += tb == Trans::kNo ? 'N' : 'T';
  name += ", m x n x k 3x5x7 4x100x20 15x33x65 29x17x300 30x70x40, beta 0 / 0.25 + bias";
  return worst.Result(std::move(name));
}

// SgemmBf16 (gemm_bf16.h) on a set with bf16 dot products, over CheckGemm's shapes and scalings,
// against the double product of the unrounded inputs; tolerance per element the bound of
// gemm_bf16.h (the inputs' bf16 rounding and float32 accumulation) plus one float32 rounding per
// epilogue operation (tests/common/nn/gemm_bf16_test.cc's bound).
KernelCheck CheckBf16Gemm(Trans ta, Trans tb) {
  const double u = 0x1p-8, e32 = 0x1p-24;
  WorstError worst;
  std::uint64_t seed = 200;
  for (const Shape& s : kShapes) {
    for (const Scaling& sc : kScalings) {
      const int lda = (ta == Trans::kNo ? s.k : s.m) + 3;
      const int ldb = (tb == Trans::kNo ? s.n : s.k) + 5;
      const int ldc = s.n + 2;
      const auto a = Normal(seed++, static_cast<std::size_t>(ta == Trans::kNo ? s.m : s.k) * lda);
      const auto b = Normal(seed++, static_cast<std::size_t>(tb == Trans::kNo ? s.k : s.n) * ldb);
      const auto bias = Normal(seed++, s.n);
      const auto c0 = Normal(seed++, static_cast<std::size_t>(s.m) * ldc);
      std::vector<float> c = c0;
      if (sc.beta == 0.0f) std::fill(c.begin(), c.end(), std::numeric_limits<float>::quiet_NaN());
      SgemmBf16(ta, tb, s.m, s.n, s.k, sc.alpha, a.data(), lda, b.data(), ldb, sc.beta, c.data(),
                ldc, sc.bias ? bias.data() : nullptr);
      const double gamma = s.k * e32 / (1 - s.k * e32);
      for (int i = 0; i < s.m; ++i) {
        for (int j = 0; j < s.n; ++j) {
          double exact = 0, abs_sum = 0;
          for (int p = 0; p < s.k; ++p) {
            const double x = ta == Trans::kNo ? a[i * lda + p] : a[p * lda + i];
            const double y = tb == Trans::kNo ? b[p * ldb + j] : b[j * ldb + p];
            exact += x * y;
            abs_sum += std::abs(x * y);
          }
          const double rest =
              (sc.beta != 0.0f ? sc.beta * c0[i * ldc + j] : 0.0) + (sc.bias ? bias[j] : 0.0);
          const double scaled = std::abs(sc.alpha) * abs_sum;
          const double tol =
              scaled * (2 * u + u * u + gamma) + 4 * e32 * (scaled + std::abs(rest)) + 1e-30;
          worst.Add(c[i * ldc + j], sc.alpha * exact + rest, tol);
        }
      }
    }
  }
  std::string name = "bf16 gemm ";
  name += ta == Trans::kNo ? 'N' : 'T';
  name += tb == Trans::kNo ? 'N' : 'T';
  name += " (" + Bf16KernelName() + "), the shapes above, beta 0 / 0.25 + bias";
  return worst.Result(std::move(name));
}

// Mlp<float> against Mlp<double> with the same weights (mlp_test.cc's ExpectFloatMatchesDouble
// and tolerances): the training forward, one row through Infer (the actor's path), and the
// backward's input and parameter gradients (fused at kFusedBackwardRows rows or more).
void CheckMlp(const MlpSpec& spec, int rows, std::uint64_t seed, std::vector<KernelCheck>* out) {
  const std::string prefix = "mlp " + spec.DebugString() + ", " + std::to_string(rows) + " rows: ";
  Mlp<float> mf(spec, seed);
  Mlp<double> md(spec, seed);  // same seed: the same weights, rounded to float
  const auto xf = Normal(seed + 1, static_cast<std::size_t>(rows) * spec.input_dim);
  const std::vector<double> xd(xf.begin(), xf.end());
  auto wsf = mf.MakeWorkspace(rows);
  auto wsd = md.MakeWorkspace(rows);
  const float* yf = mf.Forward(xf.data(), rows, wsf);
  const double* yd = md.Forward(xd.data(), rows, wsd);
  const int outputs = rows * spec.output_dim;
  WorstError forward;
  for (int i = 0; i < outputs; ++i) forward.Add(yf[i], yd[i], 1e-4 * (1 + std::abs(yd[i])));
  out->push_back(forward.Result(prefix + "forward"));

  const int row = rows / 2;
  auto iws = mf.MakeInferenceWorkspace(1);
  std::vector<float> y1(spec.output_dim);
  mf.Infer(xf.data() + static_cast<std::size_t>(row) * spec.input_dim, 1, y1.data(), iws);
  WorstError one_row;
  for (int j = 0; j < spec.output_dim; ++j) {
    const double want = yd[row * spec.output_dim + j];
    one_row.Add(y1[j], want, 1e-4 * (1 + std::abs(want)));
  }
  out->push_back(one_row.Result(prefix + "one-row inference"));

  // A loss that weighs rows differently, so that the row sums of the gradients do not cancel.
  const auto dyf = Normal(seed + 2, outputs, 1.0 / rows);
  const std::vector<double> dyd(dyf.begin(), dyf.end());
  std::vector<float> dxf(xf.size());
  std::vector<double> dxd(xf.size());
  mf.ZeroGrad();
  md.ZeroGrad();
  mf.Backward(dyf.data(), wsf, dxf.data());
  md.Backward(dyd.data(), wsd, dxd.data());
  const std::string backward = rows >= kFusedBackwardRows ? "fused backward" : "layered backward";
  double dx_scale = 0;
  for (double v : dxd) dx_scale = std::max(dx_scale, std::abs(v));
  WorstError dx;
  for (std::size_t i = 0; i < dxd.size(); ++i) dx.Add(dxf[i], dxd[i], 1e-4 * dx_scale);
  out->push_back(dx.Result(prefix + backward + ", input gradient"));

  // Parameter by parameter (the two layouts pad blocks to different alignments).
  const auto blocks = MatchingParamBlocks(spec, mf, md);
  double grad_scale = 0;
  for (double g : md.grads()) grad_scale = std::max(grad_scale, std::abs(g));
  WorstError grads;
  for (const auto& [of, od, n] : blocks) {
    for (std::size_t i = 0; i < n; ++i) {
      const double gd = md.grads()[od + i];
      grads.Add(mf.grads()[of + i], gd, 1e-3 * (1e-3 * grad_scale + std::abs(gd)));
    }
  }
  out->push_back(grads.Result(prefix + backward + ", parameter gradients"));
}

}  // namespace

std::vector<std::array<std::size_t, 3>> MatchingParamBlocks(const MlpSpec& spec,
                                                            const Mlp<float>& mf,
                                                            const Mlp<double>& md) {
  std::vector<std::array<std::size_t, 3>> blocks;
  auto add = [&](const Linear<float>& lf, const Linear<double>& ld) {
    blocks.push_back({lf.w, ld.w, static_cast<std::size_t>(lf.in) * lf.out});
    blocks.push_back({lf.b, ld.b, static_cast<std::size_t>(lf.out)});
  };
  for (int l = 0; l < static_cast<int>(spec.hidden.size()); ++l) {
    add(mf.hidden_linear(l), md.hidden_linear(l));
    if (spec.layer_norm) {
      const std::size_t width = spec.hidden[l];
      blocks.push_back({mf.ln_scale_offset(l), md.ln_scale_offset(l), width});
      blocks.push_back({mf.ln_bias_offset(l), md.ln_bias_offset(l), width});
    }
  }
  add(mf.output_linear(), md.output_linear());
  return blocks;
}

void WorstError::Add(double got, double want, double tolerance) {
  const double e = std::abs(got - want) / tolerance;
  if (!std::isnan(error_) && !(e <= error_)) error_ = e;  // e > error_, or e is NaN
  ++entries_;
}

std::vector<KernelCheck> RunKernelChecks() {
  std::vector<KernelCheck> checks;
  for (Trans ta : {Trans::kNo, Trans::kYes}) {
    for (Trans tb : {Trans::kNo, Trans::kYes}) checks.push_back(CheckGemm(ta, tb));
  }
  // The bf16 GEMM where the set runs it natively (not the tests' emulation).
  if (Bf16Available() && !Bf16Emulated()) {
    for (Trans ta : {Trans::kNo, Trans::kYes}) {
      for (Trans tb : {Trans::kNo, Trans::kYes}) checks.push_back(CheckBf16Gemm(ta, tb));
    }
  }
  // The critic's shape, narrowed: 39 inputs, LayerNorm, a scalar output (the dot kernel).
  CheckMlp({.input_dim = 39, .hidden = {64, 64}, .output_dim = 1, .layer_norm = true}, 40, 5,
           &checks);
  // A wide output (the packed kernel), no LayerNorm, past kFusedBackwardRows and ragged.
  static_assert(kFusedBackwardRows <= 1030);
  CheckMlp({.input_dim = 20, .hidden = {48, 40}, .output_dim = 16, .layer_norm = false}, 1030, 8,
           &checks);
  return checks;
}

}  // namespace dfc::nn
