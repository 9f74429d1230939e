// The bf16 GEMM (common/nn/gemm_bf16.h) against a double reference, with the bound that follows
// from rounding the inputs to bf16 (u = 2^-8 each) and accumulating in float32:
//   |C - C_exact| <= (2u + u^2 + gamma_k) sum_p |A(i, p)| |B(p, j)|  (+ beta / bias rounding).
#include "common/nn/gemm_bf16.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "common/nn/matmul_precision.h"

namespace dfc::nn {
namespace {

TEST(Bf16Test, RoundingIsToNearestEvenAndKeepsSpecials) {
  EXPECT_EQ(FloatToBf16(1.0f), 0x3F80);
  // 1 + 2^-8 is halfway between 1 and 1 + 2^-7: ties to even (1).
  EXPECT_EQ(FloatToBf16(1.0f + 0x1p-8f), 0x3F80);
  // 1 + 3 * 2^-8 is halfway between 1 + 2^-7 and 1 + 2^-6: ties to even (1 + 2^-6).
  EXPECT_EQ(FloatToBf16(1.0f + 3 * 0x1p-8f), 0x3F82);
  EXPECT_EQ(FloatToBf16(1.0f + 0x1p-8f + 0x1p-20f), 0x3F81);
  EXPECT_TRUE(std::isnan(Bf16ToFloat(FloatToBf16(std::nanf("")))));
  EXPECT_TRUE(std::isinf(Bf16ToFloat(FloatToBf16(INFINITY))));
  EXPECT_EQ(Bf16ToFloat(FloatToBf16(-2.5f)), -2.5f);
}

TEST(Bf16Test, EmulatedGemmIsWithinTheRoundingBound) {
  SetBf16Emulation(true);
  std::mt19937 rng(3);
  std::normal_distribution<float> normal;
  for (const Trans ta : {Trans::kNo, Trans::kYes}) {
    for (const Trans tb : {Trans::kNo, Trans::kYes}) {
      const int m = 37, n = 45, k = 67;
      std::vector<float> a(m * k), b(k * n), c(m * n, 0.5f);
      for (float& v : a) v = normal(rng);
      for (float& v : b) v = normal(rng);
      const int lda = ta == Trans::kNo ? k : m, ldb = tb == Trans::kNo ? n : k;
      SgemmBf16(ta, tb, m, n, k, 1.0f, a.data(), lda, b.data(), ldb, 0.0f, c.data(), n);
      const double u = 0x1p-8, gamma = k * 0x1p-24 / (1 - k * 0x1p-24);
      for (int i = 0; i < m; ++i) {
        for (int j = 0; j < n; ++j) {
          double exact = 0, abs_sum = 0;
          for (int p = 0; p < k; ++p) {
            const double x = ta == Trans::kNo ? a[i * lda + p] : a[p * lda + i];
            const double y = tb == Trans::kNo ? b[p * ldb + j] : b[j * ldb + p];
            exact += x * y;
            abs_sum += std::abs(x * y);
          }
          ASSERT_LE(std::abs(c[i * n + j] - exact), (2 * u + u * u + gamma) * abs_sum)
              << i << "," << j;
        }
      }
    }
  }
  SetBf16Emulation(false);
}

}  // namespace
}  // namespace dfc::nn
