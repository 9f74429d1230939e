// Mlp: finite-difference gradient checks of 3-hidden-layer MLPs with and without LayerNorm
// (parameters and input, double precision), the float path against the double path (layered and
// fused backward), determinism, fitting a fixed 2-D regression, and no heap allocation in steady
// state. The float tests run on each kernel set this CPU has (tests/support/isa_test.h).
#include "common/nn/mlp.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "common/nn/adam.h"
#include "common/nn/kernel_check.h"
#include "common/rng.h"
#include "tests/support/alloc_counter.h"
#include "tests/support/grad_check.h"
#include "tests/support/isa_test.h"

namespace dfc::nn {
namespace {

using testing::CheckGradient;

constexpr double kGradTolerance = 1e-6;  // relative, central differences with h = 1e-5, double

template <typename T>
std::vector<T> RandomVector(std::uint64_t seed, std::size_t n, double scale = 1.0) {
  Rng rng(seed);
  std::vector<T> v(n);
  for (auto& x : v) x = static_cast<T>(scale * rng.Normal());
  return v;
}

MlpSpec SmallSpec(bool layer_norm) {
  return {.input_dim = 5, .hidden = {7, 6, 8}, .output_dim = 3, .layer_norm = layer_norm};
}

class MlpGradTest : public ::testing::TestWithParam<bool> {};
class MlpTest : public testing::IsaTest {};
DFC_ISA_TEST_SUITE(MlpTest);

TEST_P(MlpGradTest, GradMatchesFiniteDifferencesForParamsAndInput) {
  const bool layer_norm = GetParam();
  Mlp<double> mlp(SmallSpec(layer_norm), 42);
  // Perturb the LayerNorm scale/bias and biases away from their init so their grads are generic.
  Rng rng(9);
  for (auto& p : mlp.params()) p += 0.1 * rng.Normal();
  const int rows = 70;  // three row blocks: exercises the block-partial reductions
  auto x = RandomVector<double>(1, rows * 5);
  auto w = RandomVector<double>(2, rows * 3);
  auto ws = mlp.MakeWorkspace(rows);
  auto loss = [&] {
    const double* y = mlp.Forward(x.data(), rows, ws);
    double s = 0;
    for (int i = 0; i < rows * 3; ++i) s += w[i] * y[i];
    return s;
  };
  std::vector<double> dx(rows * 5);
  mlp.ZeroGrad();
  loss();
  mlp.Backward(w.data(), ws, dx.data());
  std::vector<double> grads(mlp.grads().begin(), mlp.grads().end());

  auto rp = CheckGradient(mlp.params(), grads, loss);
  EXPECT_LT(rp.max_error, kGradTolerance)
      << "param " << rp.worst_index << ": " << rp.analytic << " vs " << rp.numeric;
  auto rx = CheckGradient(x, dx, loss);
  EXPECT_LT(rx.max_error, kGradTolerance)
      << "input " << rx.worst_index << ": " << rx.analytic << " vs " << rx.numeric;

  // Frozen network: the same input gradient, and the parameter gradients untouched.
  std::vector<double> dx_frozen(rows * 5);
  mlp.ZeroGrad();
  loss();
  mlp.Backward(w.data(), ws, dx_frozen.data(), GradMode::kInputOnly);
  EXPECT_EQ(dx_frozen, dx);
  for (double g : mlp.grads()) ASSERT_EQ(g, 0.0);

  // Backward accumulates: a second pass doubles every gradient.
  mlp.ZeroGrad();
  for (int pass = 0; pass < 2; ++pass) {
    loss();
    mlp.Backward(w.data(), ws, nullptr);
  }
  for (std::size_t i = 0; i < grads.size(); ++i) ASSERT_NEAR(mlp.grads()[i], 2 * grads[i], 1e-12);
}

INSTANTIATE_TEST_SUITE_P(WithAndWithoutLayerNorm, MlpGradTest, ::testing::Values(false, true),
                         [](const auto& param_info) {
                           return param_info.param ? "LayerNorm" : "Plain";
                         });

TEST_P(MlpTest, InitIsGlorotUniformWithZeroBiasesAndUnitScale) {
  Mlp<float> mlp({.input_dim = 39, .hidden = {512, 512}, .output_dim = 1, .layer_norm = true}, 3);
  const auto& first = mlp.hidden_linear(0);
  const double limit = std::sqrt(6.0 / (39 + 512));
  const float* w = mlp.param_set().value(first.w);
  double sum = 0, sum_sq = 0;
  for (int i = 0; i < 39 * 512; ++i) {
    ASSERT_LE(std::abs(w[i]), limit);
    sum += w[i];
    sum_sq += double(w[i]) * w[i];
  }
  const double n = 39 * 512;
  EXPECT_NEAR(sum / n, 0.0, 4 * limit / std::sqrt(3 * n));  // 4 sigma of the mean
  // E[w^2] = l^2/3 for U(-l, l); the sample mean of w^2 has std l^2 sqrt(4/45/n): allow 5 sigma.
  EXPECT_NEAR(sum_sq / n, limit * limit / 3, 5 * limit * limit * std::sqrt(4.0 / 45.0 / n));
  for (int j = 0; j < 512; ++j) {
    EXPECT_EQ(mlp.param_set().value(first.b)[j], 0.0f);
    EXPECT_EQ(mlp.param_set().value(mlp.ln_scale_offset(0))[j], 1.0f);
    EXPECT_EQ(mlp.param_set().value(mlp.ln_bias_offset(0))[j], 0.0f);
  }
  // Same seed, same weights; another seed, other weights.
  Mlp<float> same({.input_dim = 39, .hidden = {512, 512}, .output_dim = 1, .layer_norm = true}, 3);
  Mlp<float> other({.input_dim = 39, .hidden = {512, 512}, .output_dim = 1, .layer_norm = true}, 4);
  EXPECT_TRUE(std::equal(mlp.params().begin(), mlp.params().end(), same.params().begin()));
  EXPECT_FALSE(std::equal(mlp.params().begin(), mlp.params().end(), other.params().begin()));
}

// The float path (fused forward; layered backward below kFusedBackwardRows rows, fused above it)
// against the double reference, same weights: outputs, input gradient and every parameter
// gradient (the scalar output's 1 x 512 kernel, the 512-wide hidden kernels, the 39-input first
// layer, biases and LayerNorm parameters).
void ExpectFloatMatchesDouble(const MlpSpec& spec, int rows, std::uint64_t seed) {
  Mlp<float> mf(spec, seed);
  Mlp<double> md(spec, seed);  // same seed: the same weights, rounded to float
  auto xf = RandomVector<float>(seed + 1, rows * spec.input_dim);
  std::vector<double> xd(xf.begin(), xf.end());
  auto wsf = mf.MakeWorkspace(rows);
  auto wsd = md.MakeWorkspace(rows);
  const float* yf = mf.Forward(xf.data(), rows, wsf);
  const double* yd = md.Forward(xd.data(), rows, wsd);
  const int outputs = rows * spec.output_dim;
  for (int i = 0; i < outputs; ++i) ASSERT_NEAR(yf[i], yd[i], 1e-4 * (1 + std::abs(yd[i])));
  // A loss that weighs rows differently, so that the row sums of the gradients do not cancel.
  auto dyf = RandomVector<float>(seed + 2, outputs, 1.0 / rows);
  std::vector<double> dyd(dyf.begin(), dyf.end());
  std::vector<float> dxf(rows * spec.input_dim);
  std::vector<double> dxd(rows * spec.input_dim);
  mf.ZeroGrad();
  md.ZeroGrad();
  mf.Backward(dyf.data(), wsf, dxf.data());
  md.Backward(dyd.data(), wsd, dxd.data());
  double dx_scale = 0;
  for (double v : dxd) dx_scale = std::max(dx_scale, std::abs(v));
  for (std::size_t i = 0; i < dxd.size(); ++i) ASSERT_NEAR(dxf[i], dxd[i], 1e-4 * dx_scale);
  // Parameter by parameter (the two layouts pad blocks to different alignments).
  const auto blocks = MatchingParamBlocks(spec, mf, md);
  double max_rel = 0, grad_scale = 0;
  for (double g : md.grads()) grad_scale = std::max(grad_scale, std::abs(g));
  for (const auto& [of, od, n] : blocks) {
    for (std::size_t i = 0; i < n; ++i) {
      const double gf = mf.grads()[of + i], gd = md.grads()[od + i];
      max_rel = std::max(max_rel, std::abs(gf - gd) / (1e-3 * grad_scale + std::abs(gd)));
    }
  }
  EXPECT_LT(max_rel, 1e-3);
  // The same Backward without parameter gradients: the same dx, the gradients untouched.
  std::vector<float> dx_only(dxf.size());
  std::vector<float> grads(mf.grads().begin(), mf.grads().end());
  mf.Backward(dyf.data(), wsf, dx_only.data(), GradMode::kInputOnly);
  EXPECT_TRUE(dx_only == dxf);
  EXPECT_TRUE(std::equal(grads.begin(), grads.end(), mf.grads().begin()));
}

TEST_P(MlpTest, FloatPathMatchesDoubleReferenceAtPaperWidth) {
  ExpectFloatMatchesDouble(
      {.input_dim = 39, .hidden = {512, 512, 512, 512}, .output_dim = 1, .layer_norm = true}, 40,
      5);
}

TEST_P(MlpTest, FusedBackwardMatchesDoubleReference) {
  // Past kFusedBackwardRows, ragged (not a whole number of row blocks, an odd row count).
  static_assert(kFusedBackwardRows <= 1101);
  ExpectFloatMatchesDouble(
      {.input_dim = 39, .hidden = {512, 512}, .output_dim = 1, .layer_norm = true}, 1101, 7);
  ExpectFloatMatchesDouble(
      {.input_dim = 20, .hidden = {96, 64}, .output_dim = 16, .layer_norm = false}, 1500, 8);
}

TEST_P(MlpTest, InferEqualsTrainingForward) {
  const MlpSpec spec{
      .input_dim = 29, .hidden = {512, 512, 512}, .output_dim = 8, .layer_norm = true};
  Mlp<float> mlp(spec, 8);
  const int rows = 100;
  auto x = RandomVector<float>(9, rows * 29);
  auto ws = mlp.MakeWorkspace(rows);
  auto iws = mlp.MakeInferenceWorkspace(rows);
  std::vector<float> y(rows * 8);
  const float* yt = mlp.Forward(x.data(), rows, ws);
  mlp.Infer(x.data(), rows, y.data(), iws);
  for (int i = 0; i < rows * 8; ++i) ASSERT_EQ(y[i], yt[i]) << i;
  // One row on its own (the actor's case) agrees with the same row inside a batch.
  std::vector<float> y1(8);
  mlp.Infer(x.data() + 17 * 29, 1, y1.data(), iws);
  for (int j = 0; j < 8; ++j) EXPECT_NEAR(y1[j], y[17 * 8 + j], 1e-5f * (1 + std::abs(y1[j])));
}

// The fused inference path (row blocks through every layer) against the layered training forward:
// bitwise equal for row counts that leave partial micro-tiles and blocks, for narrow (dot kernel)
// and wide (packed kernel) outputs, with and without LayerNorm, on 1 and 2 threads; and
// InferPacked after one PackForInference equals Infer.
TEST_P(MlpTest, FusedInferEqualsTrainingForwardForAnyRowsAndThreads) {
  const int saved = omp_get_max_threads();
  for (const bool ln : {false, true}) {
    for (const int out : {1, 51}) {
      const MlpSpec spec{.input_dim = 39, .hidden = {96, 80}, .output_dim = out, .layer_norm = ln};
      Mlp<float> mlp(spec, 21);
      const int max_rows = 700;
      auto x = RandomVector<float>(22, max_rows * 39);
      auto ws = mlp.MakeWorkspace(max_rows);
      auto iws = mlp.MakeInferenceWorkspace(max_rows);
      std::vector<float> y(max_rows * out), yp(max_rows * out);
      for (const int rows : {5, 13, 15, 112, 257, 700}) {
        const float* yt = mlp.Forward(x.data(), rows, ws);
        for (const int threads : {1, 2}) {
          omp_set_num_threads(threads);
          mlp.Infer(x.data(), rows, y.data(), iws);
          mlp.PackForInference(iws);
          mlp.InferPacked(x.data(), rows, yp.data(), iws);
          for (int i = 0; i < rows * out; ++i) {
            ASSERT_EQ(y[i], yt[i]) << "ln " << ln << " out " << out << " rows " << rows
                                   << " threads " << threads << " at " << i;
            ASSERT_EQ(yp[i], yt[i]) << i;
          }
        }
      }
    }
  }
  omp_set_num_threads(saved);
}

// The fused Euler integration (row blocks through all steps, the conditioning's first-layer share
// once per block, LayerNorm folded into the next layer) against the plain loop of step-by-step
// Infer: equal to float rounding, for scalar flows (DFC's returns: the output as a dot product)
// and 8-dim ones (the BC flow's actions), with and without LayerNorm, ragged row counts; and
// bitwise the same on 1 and 2 threads.
TEST_P(MlpTest, FusedEulerMatchesStepByStepInfer) {
  const int saved = omp_get_max_threads();
  for (const int x_dim : {1, 8}) {
    for (const bool ln : {false, true}) {
      const int cond_dim = 37;
      const MlpSpec spec{.input_dim = cond_dim + x_dim + 1,
                         .hidden = {96, 96, 64},
                         .output_dim = x_dim,
                         .layer_norm = ln};
      Mlp<float> field(spec, 31);
      const int steps = 10, max_rows = 400;
      auto ws = field.MakeInferenceWorkspace(max_rows);
      for (const int rows : {5, 113, 400}) {
        const int w = spec.input_dim;
        auto input = RandomVector<float>(32, rows * w);
        auto x0 = RandomVector<float>(33, rows * x_dim);
        // Reference: x and t written into the rows, Infer, x += dt v.
        std::vector<float> ref = x0, v(rows * x_dim), rows_in = input;
        for (int k = 0; k < steps; ++k) {
          for (int r = 0; r < rows; ++r) {
            for (int d = 0; d < x_dim; ++d) rows_in[r * w + cond_dim + d] = ref[r * x_dim + d];
            rows_in[r * w + cond_dim + x_dim] = static_cast<float>(k) / steps;
          }
          field.Infer(rows_in.data(), rows, v.data(), ws);
          for (int i = 0; i < rows * x_dim; ++i) ref[i] += v[i] / steps;
        }
        std::vector<std::vector<float>> got;
        for (const int threads : {1, 2}) {
          omp_set_num_threads(threads);
          std::vector<float> x = x0, scratch(rows * x_dim);
          field.IntegrateEuler(input.data(), x.data(), rows, steps, scratch.data(), ws);
          got.push_back(x);
        }
        for (int i = 0; i < rows * x_dim; ++i) {
          ASSERT_NEAR(got[0][i], ref[i], 2e-5f * (1 + std::abs(ref[i])))
              << "x_dim " << x_dim << " rows " << rows << " at " << i;
        }
        EXPECT_TRUE(got[0] == got[1]) << "x_dim " << x_dim << " rows " << rows;
      }
    }
  }
  omp_set_num_threads(saved);
}

// The Strassen path of the Euler integration (DFC's return ODE at widths of 256 and more): against
// step-by-step Infer to float rounding, as the classical fused path, for row counts with a short
// last block and an odd one (a row without its Strassen partner); bitwise the same on 1 and 2
// threads; and really another path (not the classical bits).
TEST_P(MlpTest, StrassenEulerMatchesStepByStepInferOnAnyThreadCount) {
  const MlpSpec spec{
      .input_dim = 39, .hidden = {384, 384, 384}, .output_dim = 1, .layer_norm = true};
  if (!StrassenEulerApplies(spec))
    GTEST_SKIP() << KernelIsaName(isa()) << ": IntegrateEuler runs classic";
  EXPECT_FALSE(StrassenEulerApplies(
      {.input_dim = 39, .hidden = {128, 128}, .output_dim = 1, .layer_norm = true}));  // narrow
  EXPECT_FALSE(StrassenEulerApplies(
      {.input_dim = 39, .hidden = {384, 256}, .output_dim = 1, .layer_norm = true}));  // unequal
  EXPECT_FALSE(StrassenEulerApplies(
      {.input_dim = 39, .hidden = {384, 384}, .output_dim = 2, .layer_norm = true}));  // no dot
  EXPECT_FALSE(StrassenEulerApplies(
      {.input_dim = 39, .hidden = {384, 384}, .output_dim = 1, .layer_norm = false}));
  const int saved = omp_get_max_threads();
  Mlp<float> field(spec, 41);
  const int steps = 10, max_rows = 400, w = spec.input_dim;
  auto strassen = field.MakeInferenceWorkspace(max_rows, MatmulAlgorithm::kStrassen);
  auto classic = field.MakeInferenceWorkspace(max_rows);
  for (const int rows : {5, 113, 400}) {
    auto input = RandomVector<float>(42, rows * w);
    auto x0 = RandomVector<float>(43, rows);
    std::vector<float> ref = x0, v(rows), rows_in = input;
    for (int k = 0; k < steps; ++k) {
      for (int r = 0; r < rows; ++r) {
        rows_in[r * w + 37] = ref[r];
        rows_in[r * w + 38] = static_cast<float>(k) / steps;
      }
      field.Infer(rows_in.data(), rows, v.data(), classic);
      for (int i = 0; i < rows; ++i) ref[i] += v[i] / steps;
    }
    std::vector<std::vector<float>> got;
    for (const int threads : {1, 2}) {
      omp_set_num_threads(threads);
      std::vector<float> x = x0, scratch(rows);
      field.IntegrateEuler(input.data(), x.data(), rows, steps, scratch.data(), strassen);
      got.push_back(x);
    }
    std::vector<float> xc = x0, scratch(rows);
    field.IntegrateEuler(input.data(), xc.data(), rows, steps, scratch.data(), classic);
    for (int i = 0; i < rows; ++i) {
      ASSERT_NEAR(got[0][i], ref[i], 2e-5f * (1 + std::abs(ref[i])))
          << "rows " << rows << " at " << i;
    }
    EXPECT_TRUE(got[0] == got[1]) << "rows " << rows;
    EXPECT_FALSE(got[0] == xc) << "rows " << rows << ": the Strassen workspace ran classic";
  }
  omp_set_num_threads(saved);
}

class MlpThreadsTest : public testing::IsaTestWithParam<int> {};

// 600 rows: the layered backward; 1501: the fused one (fixed row blocks, split kernel gradients).
DFC_ISA_TEST_SUITE_WITH(MlpThreadsTest, int, ::testing::Values(600, 1501));

TEST_P(MlpThreadsTest, BitwiseIdenticalForOneAndTwoThreads) {
  const MlpSpec spec{
      .input_dim = 39, .hidden = {512, 512, 512}, .output_dim = 1, .layer_norm = true};
  const int rows = param();
  auto x = RandomVector<float>(10, rows * 39);
  auto dy = RandomVector<float>(11, rows);
  auto run = [&](int threads) {
    omp_set_num_threads(threads);
    Mlp<float> mlp(spec, 12);
    auto ws = mlp.MakeWorkspace(rows);
    std::vector<float> dx(rows * 39);
    mlp.ZeroGrad();
    std::vector<float> out(mlp.Forward(x.data(), rows, ws), ws.output() + rows);
    mlp.Backward(dy.data(), ws, dx.data());
    out.insert(out.end(), dx.begin(), dx.end());
    out.insert(out.end(), mlp.grads().begin(), mlp.grads().end());
    return out;
  };
  const int saved = omp_get_max_threads();
  const auto one = run(1);
  const auto two = run(2);
  omp_set_num_threads(saved);
  ASSERT_EQ(one.size(), two.size());
  EXPECT_TRUE(one == two);
}

TEST_P(MlpTest, FitsFixedNonlinearRegression) {
  // y = sin(2 x1) cos(x2) + 0.5 x1 x2 on [-1, 1]^2 (variance ~0.2). A 2 -> [64, 64] -> 1 MLP with
  // LayerNorm and Adam (lr 1e-3, batch 256, 1500 steps, seed 1) must reach held-out MSE < 5e-3.
  auto target = [](double a, double b) { return std::sin(2 * a) * std::cos(b) + 0.5 * a * b; };
  Mlp<float> mlp({.input_dim = 2, .hidden = {64, 64}, .output_dim = 1, .layer_norm = true}, 1);
  Adam<float> adam(mlp.params().size(), {.learning_rate = 1e-3});
  const int batch = 256;
  auto ws = mlp.MakeWorkspace(batch);
  std::vector<float> x(batch * 2), y(batch), dy(batch);
  Rng rng(1);
  for (int step = 0; step < 1500; ++step) {
    for (int i = 0; i < batch; ++i) {
      x[2 * i] = float(rng.Uniform(-1, 1));
      x[2 * i + 1] = float(rng.Uniform(-1, 1));
      y[i] = float(target(x[2 * i], x[2 * i + 1]));
    }
    const float* pred = mlp.Forward(x.data(), batch, ws);
    for (int i = 0; i < batch; ++i) dy[i] = 2.0f * (pred[i] - y[i]) / batch;  // d mean((p-y)^2)
    mlp.ZeroGrad();
    mlp.Backward(dy.data(), ws, nullptr);
    adam.Step(mlp.params(), mlp.grads());
  }
  // Held-out grid.
  const int g = 41;
  std::vector<float> xg(g * g * 2), yg(g * g);
  auto iws = mlp.MakeInferenceWorkspace(g * g);
  for (int i = 0; i < g; ++i)
    for (int j = 0; j < g; ++j) {
      xg[2 * (i * g + j)] = -1.0f + 2.0f * i / (g - 1);
      xg[2 * (i * g + j) + 1] = -1.0f + 2.0f * j / (g - 1);
    }
  mlp.Infer(xg.data(), g * g, yg.data(), iws);
  double mse = 0;
  for (int k = 0; k < g * g; ++k) {
    const double e = yg[k] - target(xg[2 * k], xg[2 * k + 1]);
    mse += e * e;
  }
  mse /= g * g;
  EXPECT_LT(mse, 5e-3);
}

TEST_P(MlpThreadsTest, NoHeapAllocationInSteadyState) {
  const MlpSpec spec{
      .input_dim = 39, .hidden = {512, 512, 512, 512}, .output_dim = 1, .layer_norm = true};
  Mlp<float> mlp(spec, 13);
  Adam<float> adam(mlp.params().size(), {});
  const int rows = param() / 2 * 2;  // 600 or 1500, then 550 / 500 or 1450 / 1400 rows
  auto ws = mlp.MakeWorkspace(rows);
  auto iws = mlp.MakeInferenceWorkspace(rows);
  auto x = RandomVector<float>(14, rows * 39);
  auto dy = RandomVector<float>(15, rows);
  std::vector<float> dx(rows * 39), y(rows);
  omp_set_num_threads(2);
  auto step = [&](int r) {
    mlp.ZeroGrad();
    mlp.Forward(x.data(), r, ws);
    mlp.Backward(dy.data(), ws, dx.data());
    mlp.Backward(dy.data(), ws, dx.data(), GradMode::kInputOnly);
    adam.Step(mlp.params(), mlp.grads());
    mlp.Infer(x.data(), r, y.data(), iws);
    mlp.Infer(x.data(), 1, y.data(), iws);
  };
  step(rows);  // warm-up: thread pool, per-thread GEMM packing buffers
  testing::ScopedAllocCounter counter;
  for (int i = 0; i < 3; ++i) step(rows - 50 * i);  // smaller batches fit the same workspaces
  EXPECT_EQ(counter.count(), 0);
}

}  // namespace
}  // namespace dfc::nn
