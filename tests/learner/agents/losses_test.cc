// Finite-difference checks (double) of the losses' gradients, and the quantile loss's defining
// properties: the sorted form fits quantiles, the unsorted form collapses to a median fit.
#include "learner/agents/losses.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "common/rng.h"
#include "tests/support/grad_check.h"
#include "tests/support/isa_test.h"

namespace dfc::learner {
namespace {

using testing::CheckGradient;

std::vector<double> Normal(std::uint64_t seed, int n, double scale = 1.0) {
  Rng rng(seed);
  std::vector<double> v(n);
  for (auto& x : v) x = scale * rng.Normal();
  return v;
}

TEST(LossesTest, MseGradMatchesFiniteDifferences) {
  auto pred = Normal(1, 40), target = Normal(2, 40), grad = std::vector<double>(40);
  MseLoss(pred.data(), target.data(), 40, grad.data());
  std::vector<double> scratch(40);
  auto r = CheckGradient(pred, grad,
                         [&] { return MseLoss(pred.data(), target.data(), 40, scratch.data()); });
  EXPECT_LT(r.max_error, 1e-7) << r.worst_index;
}

// The quantile Huber loss is piecewise smooth (a sort, and Huber's switch at |u| = kappa): central
// differences straddling a switch err by O(h) there, hence 1e-5 rather than 1e-7.
TEST(LossesTest, QuantileHuberGradMatchesFiniteDifferencesSortedAndUnsorted) {
  const int batch = 3, m = 7;
  for (bool sort : {true, false}) {
    for (double kappa : {1.0, 0.3}) {
      auto pred = Normal(3, batch * m, 2.0), target = Normal(4, batch * m, 2.0);
      std::vector<double> grad(batch * m), scratch(batch * m);
      std::vector<int> order(batch * m);
      QuantileHuberLoss(pred.data(), target.data(), batch, m, kappa, sort, order.data(),
                        grad.data());
      auto loss = [&] {
        return QuantileHuberLoss(pred.data(), target.data(), batch, m, kappa, sort, order.data(),
                                 scratch.data());
      };
      auto r = CheckGradient(pred, grad, loss, 1e-6);
      EXPECT_LT(r.max_error, 1e-5)
          << "sort " << sort << " kappa " << kappa << " at " << r.worst_index;
    }
  }
}

// The float loss (each kernel set's vector copy of the row loop, common/nn/elementwise.h) against
// the double one: loss and gradients to float rounding, M = 51 (whole vectors and a ragged end).
TEST(LossesTest, FloatQuantileHuberMatchesDoubleOnEveryKernelSet) {
  const int batch = 5, m = 51;
  const auto pred = Normal(5, batch * m, 2.0), target = Normal(6, batch * m, 2.0);
  const std::vector<float> pf(pred.begin(), pred.end()), tf(target.begin(), target.end());
  std::vector<double> grad(batch * m);
  std::vector<int> order(batch * m);
  for (const double kappa : {1.0, 0.1}) {
    const double want = QuantileHuberLoss(pred.data(), target.data(), batch, m, kappa, true,
                                          order.data(), grad.data());
    for (const nn::KernelIsa isa : nn::CpuIsas()) {
      ::dfc::testing::ScopedIsa scoped(isa);
      std::vector<float> gf(batch * m);
      const double got =
          QuantileHuberLoss(pf.data(), tf.data(), batch, m, kappa, true, order.data(), gf.data());
      EXPECT_NEAR(got, want, 1e-5 * (1 + std::abs(want))) << nn::KernelIsaName(isa);
      for (int i = 0; i < batch * m; ++i) {
        ASSERT_NEAR(gf[i], grad[i], 1e-6 + 1e-5 * std::abs(grad[i]))
            << nn::KernelIsaName(isa) << " kappa " << kappa << " at " << i;
      }
    }
  }
}

// Why DFC sorts (docs/readings.md A1): a noise-to-return generator z(xi) = a + b xi trained
// with the quantile Huber loss (kappa 1) against samples of N(3, 2^2). Pairing the i-th *smallest*
// output with tau_i fits the distribution's spread; pairing outputs with tau_i in draw order makes
// every tau act on the whole distribution, which averages to a median fit and collapses the
// spread (b -> 0). (With kappa = 1 the loss fits Huber quantiles, which for sigma = 2 lie inside
// the true quantiles: b settles near 1.6, not 2; kappa -> 0 would give 2, much more slowly.)
TEST(LossesTest, SortingIsWhatLetsANoiseInputCriticFitASpread) {
  const int m = 51, batch = 8;
  for (bool sort : {true, false}) {
    double a = 0.0, b = 0.5;
    Rng rng(7);
    std::vector<double> xi(batch * m), pred(batch * m), target(batch * m), grad(batch * m);
    std::vector<int> order(batch * m);
    for (int it = 0; it < 3000; ++it) {
      for (int k = 0; k < batch * m; ++k) {
        xi[k] = rng.Normal();
        pred[k] = a + b * xi[k];
        target[k] = 3.0 + 2.0 * rng.Normal();
      }
      QuantileHuberLoss(pred.data(), target.data(), batch, m, 1.0, sort, order.data(), grad.data());
      double ga = 0, gb = 0;
      for (int k = 0; k < batch * m; ++k) {
        ga += grad[k];
        gb += grad[k] * xi[k];
      }
      a -= 1.0 * ga;
      b -= 1.0 * gb;
    }
    if (sort) {
      EXPECT_NEAR(a, 3.0, 0.15);
      EXPECT_GT(std::abs(b), 1.4);  // most of the spread of N(3, 2^2)
      EXPECT_LT(std::abs(b), 2.1);
    } else {
      EXPECT_NEAR(a, 3.0, 0.15);    // the median is still found...
      EXPECT_LT(std::abs(b), 0.2);  // ...but the distribution collapses to it
    }
  }
}

}  // namespace
}  // namespace dfc::learner
