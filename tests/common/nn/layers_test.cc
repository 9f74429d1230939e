// Finite-difference gradient checks (double precision) for Linear, GELU and LayerNorm, and the
// float fast paths of GELU and LayerNorm against straightforward double references.
//
// Every check uses the loss L = sum_ij w_ij * y_ij with fixed random weights w, so dL/dy = w, and
// the stated tolerance is on the max relative error of CheckGradient (tests/support/grad_check.h).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "common/nn/gelu.h"
#include "common/nn/layer_norm.h"
#include "common/nn/linear.h"
#include "common/nn/param_set.h"
#include "common/rng.h"
#include "tests/support/grad_check.h"

namespace dfc::nn {
namespace {

using testing::CheckGradient;

constexpr double kGradTolerance = 1e-6;  // central differences, h = 1e-5, in double

std::vector<double> RandomVector(Rng& rng, std::size_t n, double scale = 1.0) {
  std::vector<double> v(n);
  for (auto& x : v) x = scale * rng.Normal();
  return v;
}

double Dot(const std::vector<double>& a, const double* b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

TEST(LinearTest, GradMatchesFiniteDifferencesForWeightsBiasAndInput) {
  Rng rng(7);
  const int rows = 37, in = 6, out = 5;  // 37 rows: more than one row block
  ParamSet<double> params;
  auto layer = Linear<double>::Reserve(params, in, out);
  params.Allocate();
  for (auto& p : params.values()) p = rng.Normal();
  std::vector<double> x = RandomVector(rng, rows * in), w = RandomVector(rng, rows * out);
  std::vector<double> y(rows * out), dx(rows * in);
  auto loss = [&] {
    layer.Forward(params, x.data(), rows, y.data());
    return Dot(w, y.data());
  };
  // Analytic: dW = x^T w, db = column sums of w, dx = w W^T.
  params.ZeroGrad();
  layer.AccumulateWeightGrad(params, x.data(), w.data(), rows);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < out; ++j) params.grad(layer.b)[j] += w[i * out + j];
  layer.InputGrad(params, w.data(), rows, dx.data());

  std::vector<double> grads(params.grads().begin(), params.grads().end());
  auto r = CheckGradient(params.values(), grads, loss);
  EXPECT_LT(r.max_error, kGradTolerance)
      << "param " << r.worst_index << ": " << r.analytic << " vs " << r.numeric;
  auto rx = CheckGradient(x, dx, loss);
  EXPECT_LT(rx.max_error, kGradTolerance) << "input " << rx.worst_index;
}

TEST(GeluTest, GradMatchesFiniteDifferences) {
  // GELU is element-wise, so each element is checked on its own one-element loss: the finite
  // difference then carries the rounding error of one term, not of a long sum.
  Rng rng(11);
  std::vector<double> xs = RandomVector(rng, 300, 2.0);
  xs[0] = 0.0;
  xs[1] = 6.0;
  xs[2] = -6.0;
  for (double x0 : xs) {
    std::vector<double> x = {x0}, y(1), d(1), dx(1);
    const double w = 1.0 + rng.UniformDouble();
    auto loss = [&] {
      GeluForward(x.data(), 1, y.data(), static_cast<double*>(nullptr));
      return w * y[0];
    };
    GeluForward(x.data(), 1, y.data(), d.data());
    GeluBackward(&w, d.data(), 1, dx.data());
    auto r = CheckGradient(x, dx, loss);
    ASSERT_LT(r.max_error, kGradTolerance) << "at x=" << x0;
  }
}

TEST(GeluTest, MatchesTanhFormulaAndKnownValues) {
  // jax.nn.gelu(approximate=True) reference values, computed from the formula in double.
  auto reference = [](double x) {
    return 0.5 * x * (1.0 + std::tanh(std::sqrt(2.0 / M_PI) * (x + 0.044715 * x * x * x)));
  };
  EXPECT_NEAR(reference(1.0), 0.8411919906082768, 1e-15);
  EXPECT_NEAR(reference(-1.0), -0.15880800939172324, 1e-15);
  Rng rng(3);
  std::vector<float> x(1000), y(1000), d(1000);
  for (auto& v : x) v = static_cast<float>(4.0 * rng.Normal());
  GeluForward(x.data(), 1000, y.data(), d.data());
  for (int i = 0; i < 1000; ++i) {
    const double xd = x[i];
    const double t = std::tanh(std::sqrt(2.0 / M_PI) * (xd + 0.044715 * xd * xd * xd));
    const double dref = 0.5 * (1 + t) + 0.5 * xd * (1 - t * t) * std::sqrt(2.0 / M_PI) *
                                            (1 + 3 * 0.044715 * xd * xd);
    // float path (Eigen's vectorised tanh): within a few float ulps of the double formula.
    EXPECT_NEAR(y[i], reference(xd), 2e-6 * (1 + std::abs(xd))) << "x=" << xd;
    EXPECT_NEAR(d[i], dref, 5e-6) << "x=" << xd;
  }
}

TEST(GeluTest, InPlaceForwardEqualsOutOfPlace) {
  Rng rng(5);
  std::vector<float> x(777), y(777), d(777);
  for (auto& v : x) v = static_cast<float>(rng.Normal());
  std::vector<float> z = x;
  GeluForward(x.data(), 777, y.data(), d.data());
  std::vector<float> in_place = x;
  GeluForward(in_place.data(), 777, in_place.data(), static_cast<float*>(nullptr));
  GeluForward(z.data(), 777, y.data(), z.data());  // derivative over the input, as Mlp does
  EXPECT_EQ(in_place, y);
  EXPECT_EQ(z, d);
}

TEST(LayerNormTest, GradMatchesFiniteDifferencesForInputScaleAndBias) {
  Rng rng(13);
  const int n = 24;
  std::vector<double> x = RandomVector(rng, n, 3.0), w = RandomVector(rng, n);
  std::vector<double> gamma_beta = RandomVector(rng, 2 * n);  // [gamma | beta]
  std::vector<double> y(n), xhat(n), dx(n), dgb(2 * n, 0.0);
  auto loss = [&] {
    LayerNormRowForward(x.data(), n, gamma_beta.data(), gamma_beta.data() + n,
                        static_cast<double*>(nullptr), y.data());
    return Dot(w, y.data());
  };
  const double rstd = LayerNormRowForward(x.data(), n, gamma_beta.data(), gamma_beta.data() + n,
                                          xhat.data(), y.data());
  LayerNormRowBackward(w.data(), xhat.data(), rstd, gamma_beta.data(), n, dx.data(), dgb.data(),
                       dgb.data() + n);
  auto rx = CheckGradient(x, dx, loss);
  EXPECT_LT(rx.max_error, kGradTolerance) << "input " << rx.worst_index;
  auto rp = CheckGradient(gamma_beta, dgb, loss);
  EXPECT_LT(rp.max_error, kGradTolerance) << "param " << rp.worst_index;
}

TEST(LayerNormTest, FloatRowMatchesDoubleReference) {
  Rng rng(17);
  const int n = 512;
  std::vector<float> x(n), gamma(n), beta(n), y(n), xhat(n);
  for (int i = 0; i < n; ++i) {
    x[i] = static_cast<float>(5.0 + 2.0 * rng.Normal());  // an offset mean, as after GELU
    gamma[i] = static_cast<float>(1.0 + 0.1 * rng.Normal());
    beta[i] = static_cast<float>(0.1 * rng.Normal());
  }
  const float rstd =
      LayerNormRowForward(x.data(), n, gamma.data(), beta.data(), xhat.data(), y.data());
  double mean = 0, var = 0;
  for (float v : x) mean += v;
  mean /= n;
  for (float v : x) var += (v - mean) * (v - mean);
  var /= n;
  const double rstd_ref = 1.0 / std::sqrt(var + 1e-6);
  EXPECT_NEAR(rstd, rstd_ref, 1e-6 * rstd_ref);
  for (int i = 0; i < n; ++i) {
    const double xh = (x[i] - mean) * rstd_ref;
    EXPECT_NEAR(xhat[i], xh, 1e-5);
    EXPECT_NEAR(y[i], gamma[i] * xh + beta[i], 1e-5);
  }
}

TEST(LayerNormTest, ConstantRowIsFiniteThanksToEpsilon) {
  std::vector<float> x(64, 3.0f), gamma(64, 1.0f), beta(64, 0.5f), y(64);
  const float rstd = LayerNormRowForward(x.data(), 64, gamma.data(), beta.data(),
                                         static_cast<float*>(nullptr), y.data());
  EXPECT_NEAR(rstd, 1000.0f, 1e-2f);  // 1/sqrt(0 + 1e-6)
  for (float v : y) EXPECT_FLOAT_EQ(v, 0.5f);
}

}  // namespace
}  // namespace dfc::nn
