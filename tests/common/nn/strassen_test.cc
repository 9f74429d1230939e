// Strassen's B combinations (strassen.h): each packed form is the packed combination of
// diag(scale) B it should be, bit for bit, and the seven products with the header's sums rebuild
// A B to float rounding.
#include "common/nn/strassen.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "common/aligned_buffer.h"
#include "common/nn/gemm.h"
#include "common/rng.h"
#include "tests/support/isa_test.h"

namespace dfc::nn {
namespace {

std::vector<float> Random(Rng& rng, std::size_t n) {
  std::vector<float> v(n);
  for (auto& x : v) x = static_cast<float>(rng.Normal());
  return v;
}

class StrassenTest : public testing::IsaTest {};
DFC_ISA_TEST_SUITE(StrassenTest);

TEST_P(StrassenTest, PaysOnlyForWideWholeVectorHalves) {
  EXPECT_TRUE(StrassenPays(512));
  EXPECT_TRUE(StrassenPays(256));
  EXPECT_FALSE(StrassenPays(128));  // the gain is within noise
  EXPECT_FALSE(StrassenPays(400));  // halves of 200: not whole 16-float vectors
}

TEST_P(StrassenTest, PackedFormsAreTheScaledCombinations) {
  const int k = 64, n = 96, k2 = k / 2, n2 = n / 2;
  Rng rng(3);
  const auto b = Random(rng, k * n), scale = Random(rng, k);
  AlignedBuffer<float> packed(StrassenPackedBSize(k, n)), scratch(StrassenPackScratchSize(k, n));
  StrassenPackB(k, n, b.data(), n, scale.data(), packed.data(), scratch.data());
  // Block (r, c) of diag(scale) B at (p, j).
  auto blk = [&](int r, int c, int p, int j) {
    return scale[r * k2 + p] * b[static_cast<std::size_t>(r * k2 + p) * n + c * n2 + j];
  };
  using Fn = float (*)(decltype(blk)&, int, int);
  const Fn want[7] = {
      [](decltype(blk)& B, int p, int j) { return B(0, 0, p, j) + B(1, 1, p, j); },
      [](decltype(blk)& B, int p, int j) { return B(0, 0, p, j); },
      [](decltype(blk)& B, int p, int j) { return B(0, 1, p, j) - B(1, 1, p, j); },
      [](decltype(blk)& B, int p, int j) { return B(1, 0, p, j) - B(0, 0, p, j); },
      [](decltype(blk)& B, int p, int j) { return B(1, 1, p, j); },
      [](decltype(blk)& B, int p, int j) { return B(0, 0, p, j) + B(0, 1, p, j); },
      [](decltype(blk)& B, int p, int j) { return B(1, 0, p, j) + B(1, 1, p, j); },
  };
  const std::size_t slot = StrassenFormSize(k, n);
  AlignedBuffer<float> expect(slot);
  std::vector<float> combo(k2 * n2);
  for (int q = 0; q < 7; ++q) {
    for (int p = 0; p < k2; ++p) {
      for (int j = 0; j < n2; ++j) combo[p * n2 + j] = want[q](blk, p, j);
    }
    SgemmPackB(Trans::kNo, k2, n2, combo.data(), n2, expect.data());
    for (std::size_t i = 0; i < slot; ++i) {
      ASSERT_EQ(packed[q * slot + i], expect[i]) << "form M" << q + 1 << " at " << i;
    }
  }
}

TEST_P(StrassenTest, SevenProductsRebuildTheProduct) {
  const int m = 30, k = 64, n = 96, h = m / 2, k2 = k / 2, n2 = n / 2;
  Rng rng(4);
  const auto a = Random(rng, m * k), b = Random(rng, k * n);
  AlignedBuffer<float> packed(StrassenPackedBSize(k, n)), scratch(StrassenPackScratchSize(k, n));
  StrassenPackB(k, n, b.data(), n, nullptr, packed.data(), scratch.data());
  auto A = [&](int r, int c, int i, int p) { return a[(r * h + i) * k + c * k2 + p]; };
  // The operands in StrassenOperand order, h x k2 each.
  std::vector<std::vector<float>> op(7, std::vector<float>(h * k2));
  for (int i = 0; i < h; ++i) {
    for (int p = 0; p < k2; ++p) {
      const float a11 = A(0, 0, i, p), a12 = A(0, 1, i, p), a21 = A(1, 0, i, p),
                  a22 = A(1, 1, i, p);
      const float v[7] = {a11, a22, a11 + a22, a21 + a22, a11 + a12, a21 - a11, a12 - a22};
      for (int o = 0; o < 7; ++o) op[o][i * k2 + p] = v[o];
    }
  }
  std::vector<std::vector<float>> prod(7, std::vector<float>(h * n2));
  for (int q = 0; q < 7; ++q) {
    SgemmPackedSerial(h, n2, k2, op[kStrassenOperandOf[q]].data(), k2,
                      packed.data() + q * StrassenFormSize(k, n), 0.0f, prod[q].data(), n2);
  }
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < n; ++j) {
      double want = 0;
      for (int p = 0; p < k; ++p) want += double(a[i * k + p]) * b[p * n + j];
      const int r = i % h, c = j % n2, at = r * n2 + c;
      auto M = [&](int q) { return prod[q - 1][at]; };
      const float got = i < h ? (j < n2 ? M(1) + M(4) - M(5) + M(7) : M(3) + M(5))
                              : (j < n2 ? M(2) + M(4) : M(1) - M(2) + M(3) + M(6));
      ASSERT_NEAR(got, want, 1e-4 * (1 + std::abs(want))) << i << "," << j;
    }
  }
}

}  // namespace
}  // namespace dfc::nn
