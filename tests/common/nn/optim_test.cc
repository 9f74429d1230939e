// Adam against a hand-computed sequence, and Polyak averaging exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "common/nn/adam.h"
#include "common/nn/polyak.h"
#include "common/rng.h"
#include "tests/support/isa_test.h"

namespace dfc::nn {
namespace {

TEST(AdamTest, MatchesHandComputedSequence) {
  // Worked by hand from optax.adam's update rule, lr 0.1, b1 0.9, b2 0.999, eps 1e-8. Step 1 is
  // m_hat = g, v_hat = g^2, so each parameter moves by lr * g / (|g| + eps):
  //   1 - 0.1 * 0.5 / (0.5 + 1e-8) = 0.900000002,  -2 + 0.1 * 1 / (1 + 1e-8) = -1.900000001.
  // Step 2, first parameter: m = 0.055, v = 0.00025975, m_hat = 0.055 / 0.19, v_hat = v / 0.001999,
  //   update = 0.1 * m_hat / (sqrt(v_hat) + eps) = 0.0803040936...
  Adam<double> adam(2, {.learning_rate = 0.1, .beta1 = 0.9, .beta2 = 0.999, .eps = 1e-8});
  std::vector<double> p = {1.0, -2.0};
  const std::vector<std::vector<double>> grads = {{0.5, -1.0}, {0.1, 2.0}, {-0.3, 0.0}};
  const double expected[3][2] = {{0.900000002, -1.900000001},
                                 {0.8196959063846518, -1.9366103534720749},
                                 {0.7986246117635081, -1.9649102620009304}};
  for (int t = 0; t < 3; ++t) {
    adam.Step(p, grads[t]);
    EXPECT_EQ(adam.step(), t + 1);
    EXPECT_NEAR(p[0], expected[t][0], 1e-14) << "step " << t + 1;
    EXPECT_NEAR(p[1], expected[t][1], 1e-14) << "step " << t + 1;
  }
}

// Each kernel set's float update (common/nn/elementwise.h) against the double one over 1,003
// parameters (whole vectors on every ISA and a ragged end), 50 steps.
TEST(AdamTest, FloatMatchesDoubleOnEveryKernelSet) {
  const int n = 1003;
  Rng rng(5);
  std::vector<double> p0(n), grads(50 * n);
  for (auto& x : p0) x = rng.Normal();
  for (auto& x : grads) x = 0.1 * rng.Normal();
  Adam<double> ad(n, {.learning_rate = 1e-2});
  std::vector<double> pd = p0;
  for (int t = 0; t < 50; ++t) ad.Step(pd, std::span<const double>(grads.data() + t * n, n));
  for (const KernelIsa isa : CpuIsas()) {
    testing::ScopedIsa scoped(isa);
    Adam<float> af(n, {.learning_rate = 1e-2});
    std::vector<float> pf(p0.begin(), p0.end()), gf(n);
    for (int t = 0; t < 50; ++t) {
      for (int i = 0; i < n; ++i) gf[i] = static_cast<float>(grads[t * n + i]);
      af.Step(pf, gf);
    }
    for (int i = 0; i < n; ++i) {
      ASSERT_NEAR(pf[i], pd[i], 2e-5 * (1 + std::abs(pd[i]))) << KernelIsaName(isa) << " at " << i;
    }
  }
}

TEST(AdamTest, FloatTracksDoubleAndZeroGradientLeavesParameterAlone) {
  Adam<float> af(3, {});
  Adam<double> ad(3, {});
  std::vector<float> pf = {0.5f, -0.25f, 2.0f};
  std::vector<double> pd = {0.5, -0.25, 2.0};
  for (int t = 0; t < 100; ++t) {
    const double g0 = std::sin(0.1 * t), g1 = 0.01 * (t % 7) - 0.03;
    std::vector<float> gf = {float(g0), float(g1), 0.0f};
    std::vector<double> gd = {double(gf[0]), double(gf[1]), 0.0};
    af.Step(pf, gf);
    ad.Step(pd, gd);
  }
  EXPECT_NEAR(pf[0], pd[0], 1e-6);
  EXPECT_NEAR(pf[1], pd[1], 1e-6);
  EXPECT_EQ(pf[2], 2.0f);  // zero gradient: m = v = 0, update exactly 0 (padding stays put)
}

// Adam::TryStep (what an agent's step takes) against Step: the same update bit for bit on every
// kernel set, float and double, over 200,003 parameters (the OpenMP chunks and a ragged end);
// a NaN, an infinite or an overflowing (g^2 > FLT_MAX) gradient anywhere is reported, and Undo
// then puts params, m, v and t back bitwise; after Commit, and with nothing pending, Undo does
// nothing.
template <typename T>
void CheckTryStep(const std::string& what) {
  const std::size_t n = 200003;
  Rng rng(9);
  std::vector<T> p0(n), g(n);
  for (auto& x : p0) x = static_cast<T>(rng.Normal());
  Adam<T> plain(n, {.learning_rate = 1e-2}), undoable(n, {.learning_rate = 1e-2});
  std::vector<T> pp = p0, pu = p0;
  auto same = [](std::span<const T> a, std::span<const T> b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
  };
  for (int t = 0; t < 3; ++t) {
    for (auto& x : g) x = static_cast<T>(0.1 * rng.Normal());
    plain.Step(pp, g);
    ASSERT_TRUE(undoable.TryStep(pu, g)) << what;
    EXPECT_TRUE(undoable.pending()) << what;
    undoable.Commit();
    ASSERT_TRUE(same(pp, pu)) << what << ": TryStep's update differs from Step's at step " << t;
    ASSERT_TRUE(same(plain.first_moment(), undoable.first_moment())) << what;
    ASSERT_TRUE(same(plain.second_moment(), undoable.second_moment())) << what;
  }
  undoable.Undo(pu);  // committed: nothing to undo
  ASSERT_TRUE(same(pp, pu)) << what;
  ASSERT_EQ(undoable.step(), 3) << what;
  const std::vector<T> m0(undoable.first_moment().begin(), undoable.first_moment().end());
  const std::vector<T> v0(undoable.second_moment().begin(), undoable.second_moment().end());
  const std::vector<T> before = pu;
  for (const T bad : {std::numeric_limits<T>::quiet_NaN(), std::numeric_limits<T>::infinity(),
                      -std::numeric_limits<T>::infinity(), std::numeric_limits<T>::max()}) {
    for (const std::size_t at : {std::size_t{0}, n / 2, n - 1}) {
      std::vector<T> bad_g = g;
      bad_g[at] = bad;
      EXPECT_FALSE(undoable.TryStep(pu, bad_g)) << what << ": " << bad << " at " << at;
      undoable.Undo(pu);
      EXPECT_FALSE(undoable.pending()) << what;
      ASSERT_TRUE(same(before, pu)) << what << ": params after Undo, " << bad << " at " << at;
      ASSERT_TRUE(same(m0, undoable.first_moment())) << what << ": m after Undo";
      ASSERT_TRUE(same(v0, undoable.second_moment())) << what << ": v after Undo";
      ASSERT_EQ(undoable.step(), 3) << what << ": t after Undo";
    }
  }
  // A good TryStep undone is undone too (an earlier part of a step that fails later).
  ASSERT_TRUE(undoable.TryStep(pu, g)) << what;
  undoable.Undo(pu);
  ASSERT_TRUE(same(before, pu)) << what;
  ASSERT_EQ(undoable.step(), 3) << what;
}

TEST(AdamTest, TryStepIsStepAndUndoRestoresBitwise) {
  CheckTryStep<double>("double");
  for (const KernelIsa isa : CpuIsas()) {
    testing::ScopedIsa scoped(isa);
    CheckTryStep<float>(std::string("float ") + KernelIsaName(isa));
  }
}

TEST(PolyakTest, UpdatesExactly) {
  std::vector<float> online = {1.0f, -2.0f, 4.0f, 0.0f};
  std::vector<float> target = {3.0f, 2.0f, -4.0f, 8.0f};
  PolyakUpdate<float>(online, target, 0.25f);  // 0.25 * online + 0.75 * target, exact in binary
  EXPECT_EQ(target, (std::vector<float>{2.5f, 1.0f, -2.0f, 6.0f}));
  PolyakUpdate<float>(online, target, 0.0f);
  EXPECT_EQ(target, (std::vector<float>{2.5f, 1.0f, -2.0f, 6.0f}));
  PolyakUpdate<float>(online, target, 1.0f);
  EXPECT_EQ(target, online);
}

TEST(PolyakTest, FqlTauMatchesFormulaOnLargeBuffers) {
  const std::size_t n = 200000;  // big enough for the OpenMP path
  std::vector<double> online(n), target(n), expected(n);
  for (std::size_t i = 0; i < n; ++i) {
    online[i] = std::sin(double(i));
    target[i] = std::cos(double(i));
    expected[i] = 0.005 * online[i] + (1 - 0.005) * target[i];
  }
  PolyakUpdate<double>(online, target, 0.005);
  for (std::size_t i = 0; i < n; ++i) ASSERT_NEAR(target[i], expected[i], 1e-15) << i;
}

}  // namespace
}  // namespace dfc::nn
