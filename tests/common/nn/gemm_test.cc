// Sgemm (the fast float kernel) against GemmReference over every transpose combination and shapes
// that hit the micro-kernel's edges.
#include "common/nn/gemm.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "common/rng.h"

namespace dfc::nn {
namespace {

struct Shape {
  int m, n, k;
};

void ExpectMatchesReference(Trans ta, Trans tb, Shape s, float alpha, float beta, bool with_bias) {
  Rng rng(1234 + s.m * 7 + s.n * 13 + s.k);
  const int lda = (ta == Trans::kNo ? s.k : s.m) + 3;  // padded leading dimensions
  const int ldb = (tb == Trans::kNo ? s.n : s.k) + 5;
  const int ldc = s.n + 2;
  const int a_rows = ta == Trans::kNo ? s.m : s.k;
  const int b_rows = tb == Trans::kNo ? s.k : s.n;
  std::vector<float> a(a_rows * lda), b(b_rows * ldb), bias(s.n), c0(s.m * ldc);
  for (auto& x : a) x = rng.Normal();
  for (auto& x : b) x = rng.Normal();
  for (auto& x : bias) x = rng.Normal();
  for (auto& x : c0) x = rng.Normal();
  std::vector<float> c_fast = c0, c_ref = c0;
  if (beta == 0.0f) {
    for (auto& x : c_fast) x = std::nanf("");  // beta == 0 must never read C
  }
  const float* bias_ptr = with_bias ? bias.data() : nullptr;
  Sgemm(ta, tb, s.m, s.n, s.k, alpha, a.data(), lda, b.data(), ldb, beta, c_fast.data(), ldc,
        bias_ptr);
  // Reference accumulated in double, so the tolerance measures the fast kernel's float error only.
  std::vector<double> ad(a.begin(), a.end()), bd(b.begin(), b.end()), cd(c0.begin(), c0.end()),
      biasd(bias.begin(), bias.end());
  GemmReference<double>(ta, tb, s.m, s.n, s.k, alpha, ad.data(), lda, bd.data(), ldb, beta,
                        cd.data(), ldc, with_bias ? biasd.data() : nullptr);
  // float32 rounding of a length-k dot product of N(0,1) terms: |error| <~ k * 2^-24 * sqrt(k).
  const double tol = 1e-5 * std::sqrt(static_cast<double>(s.k)) * (1.0 + std::sqrt(s.k));
  for (int i = 0; i < s.m; ++i) {
    for (int j = 0; j < s.n; ++j) {
      ASSERT_NEAR(c_fast[i * ldc + j], cd[i * ldc + j], tol)
          << "at (" << i << "," << j << ") m=" << s.m << " n=" << s.n << " k=" << s.k;
    }
    for (int j = s.n; j < ldc; ++j) {  // the padding of C is never written
      if (beta == 0.0f) {
        ASSERT_TRUE(std::isnan(c_fast[i * ldc + j])) << "padding written at (" << i << "," << j << ")";
      } else {
        ASSERT_EQ(c_fast[i * ldc + j], c0[i * ldc + j]) << "padding written at (" << i << "," << j << ")";
      }
    }
  }
}

TEST(GemmTest, MatchesReferenceForAllTransposesAndEdgeShapes) {
  const Shape shapes[] = {{1, 1, 1},   {1, 512, 37},  {3, 5, 7},     {14, 32, 64},
                          {15, 33, 65}, {29, 17, 300}, {256, 39, 8},  {100, 1, 512},
                          {64, 64, 1},  {257, 130, 513}};
  for (Trans ta : {Trans::kNo, Trans::kYes}) {
    for (Trans tb : {Trans::kNo, Trans::kYes}) {
      for (const Shape& s : shapes) {
        ExpectMatchesReference(ta, tb, s, 1.0f, 0.0f, false);
        ExpectMatchesReference(ta, tb, s, 0.5f, 1.0f, true);
      }
    }
  }
}

}  // namespace
}  // namespace dfc::nn
