// The bf16 GEMM (common/nn/gemm_bf16.h) on each path this CPU runs: the portable emulation
// (everywhere) and the avx512_bf16 set's vdpbf16ps kernel (where the CPU has AVX512_BF16).
//
// Against a double reference, with the bound that follows from rounding the inputs to bf16
// (u = 2^-8 each) and accumulating in float32 (gemm_bf16.h):
//   |alpha AB - alpha (AB)_exact| <= |alpha| (2u + u^2 + gamma_k) S,  S = sum_p |A(i, p) B(p, j)|,
// plus, for alpha != 1, beta and bias, one float32 rounding (2^-24 relative) per operation of
// the epilogue: 4 * 2^-24 (|alpha| S + |beta C0| + |bias|) in all.
// Between the paths: bitwise equality on inputs whose products stay normal (the emulation follows
// the instruction's order and flushing, measured here).
#include "common/nn/gemm_bf16.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <array>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "common/aligned_buffer.h"
#include "common/nn/isa.h"
#include "common/nn/matmul_precision.h"
#include "tests/support/alloc_counter.h"
#include "tests/support/isa_test.h"

namespace dfc::nn {
namespace {

std::uint32_t Bits(float x) {
  std::uint32_t u;
  std::memcpy(&u, &x, 4);
  return u;
}
float FromBits(std::uint32_t u) {
  float x;
  std::memcpy(&x, &u, 4);
  return x;
}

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
  // Float denormals become zero of their sign (vcvtneps2bf16's rule), even the largest, which
  // would otherwise round up to FLT_MIN.
  EXPECT_EQ(FloatToBf16(0x1p-130f), 0x0000);
  EXPECT_EQ(FloatToBf16(-0x1p-130f), 0x8000);
  EXPECT_EQ(FloatToBf16(FromBits(0x007FFFFFu)), 0x0000);
  EXPECT_EQ(FloatToBf16(FLT_MIN), 0x0080);
  EXPECT_EQ(FloatToBf16(-0.0f), 0x8000);
  // Overflow past the largest bf16 rounds to infinity; a signalling NaN comes back quiet.
  EXPECT_EQ(FloatToBf16(FLT_MAX), 0x7F80);
  EXPECT_EQ(FloatToBf16(FromBits(0x7F800001u)), 0x7FC0);
  EXPECT_EQ(FloatToBf16(FromBits(0xFF812345u)), 0xFFC1);
}

// ---------------------------------------------------------------------------------------------
// The paths: "emulated" everywhere, "native" where the CPU has avx512_bf16.

std::vector<std::string> Paths() {
  std::vector<std::string> paths = {"emulated"};
  if (!CpuBf16Isas().empty()) paths.push_back("native");
  return paths;
}

// Runs its scope on one path, then restores the kernel set and the emulation switch.
class ScopedPath {
 public:
  explicit ScopedPath(const std::string& path) : saved_(ActiveIsa()) {
    if (path == "native") {
      SetActiveIsa(CpuBf16Isas().front());
      SetBf16Emulation(false);
    } else {
      SetBf16Emulation(true);
    }
  }
  ~ScopedPath() {
    SetBf16Emulation(false);
    SetActiveIsa(saved_);
  }
  ScopedPath(const ScopedPath&) = delete;
  ScopedPath& operator=(const ScopedPath&) = delete;

 private:
  KernelIsa saved_;
};

class Bf16GemmTest : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override { path_ = std::make_unique<ScopedPath>(GetParam()); }
  void TearDown() override { path_.reset(); }
  bool native() const { return GetParam() == "native"; }

 private:
  std::unique_ptr<ScopedPath> path_;
};

std::string PathName(const ::testing::TestParamInfo<std::string>& path) { return path.param; }

INSTANTIATE_TEST_SUITE_P(Path, Bf16GemmTest, ::testing::ValuesIn(Paths()), PathName);

TEST_P(Bf16GemmTest, ThePathIsTheOneAskedFor) {
  ASSERT_TRUE(Bf16Available());
  EXPECT_EQ(Bf16Emulated(), !native());
  if (native()) {
    EXPECT_EQ(Bf16KernelName(), "avx512_bf16 14x32 vdpbf16ps");
    EXPECT_EQ(Bf16RowUnit(), 14);
  } else {
    EXPECT_EQ(Bf16KernelName().rfind("emulated", 0), 0u) << Bf16KernelName();
  }
}

struct Shape {
  int m, n, k;
};

// Every transpose, alpha / beta / bias, and the edges: m, n, k of 1, odd k, n off the 32-column
// panel, m off the 14-row tile, strides wider than the matrices; C's padding past n untouched.
TEST_P(Bf16GemmTest, MatchesADoubleReferenceWithinTheRoundingBound) {
  std::mt19937 rng(3);
  std::normal_distribution<float> normal;
  const Shape shapes[] = {{1, 1, 1},   {1, 33, 2},  {37, 45, 67}, {15, 32, 64},
                          {29, 65, 3}, {14, 31, 1}, {3, 1, 130},  {130, 70, 96}};
  const double u = 0x1p-8, e32 = 0x1p-24;
  for (const Shape& s : shapes) {
    for (const Trans ta : {Trans::kNo, Trans::kYes}) {
      for (const Trans tb : {Trans::kNo, Trans::kYes}) {
        for (const float alpha : {1.0f, -0.75f}) {
          for (const float beta : {0.0f, 0.5f}) {
            for (const bool with_bias : {false, true}) {
              const int m = s.m, n = s.n, k = s.k;
              const int lda = (ta == Trans::kNo ? k : m) + 3, ldb = (tb == Trans::kNo ? n : k) + 5;
              const int ldc = n + 7;
              const int a_rows = ta == Trans::kNo ? m : k, b_rows = tb == Trans::kNo ? k : n;
              std::vector<float> a(static_cast<std::size_t>(a_rows) * lda),
                  b(static_cast<std::size_t>(b_rows) * ldb), c(static_cast<std::size_t>(m) * ldc),
                  bias(n);
              for (float& v : a) v = normal(rng);
              for (float& v : b) v = normal(rng);
              for (float& v : c) v = normal(rng);
              for (float& v : bias) v = normal(rng);
              const std::vector<float> c0 = c;
              SgemmBf16(ta, tb, m, n, k, alpha, a.data(), lda, b.data(), ldb, beta, c.data(), ldc,
                        with_bias ? bias.data() : nullptr);
              const double gamma = k * e32 / (1 - k * e32);
              for (int i = 0; i < m; ++i) {
                for (int j = 0; j < ldc; ++j) {
                  const std::size_t at = static_cast<std::size_t>(i) * ldc + j;
                  if (j >= n) {
                    ASSERT_EQ(Bits(c[at]), Bits(c0[at])) << "padding written at " << i << "," << j;
                    continue;
                  }
                  double exact = 0, abs_sum = 0;
                  for (int p = 0; p < k; ++p) {
                    const double x = ta == Trans::kNo ? a[i * lda + p] : a[p * lda + i];
                    const double y = tb == Trans::kNo ? b[p * ldb + j] : b[j * ldb + p];
                    exact += x * y;
                    abs_sum += std::abs(x * y);
                  }
                  const double rest = (beta != 0 ? beta * c0[at] : 0.0) + (with_bias ? bias[j] : 0);
                  const double want = alpha * exact + rest;
                  const double tol = std::abs(alpha) * (2 * u + u * u + gamma) * abs_sum +
                                     4 * e32 *
                                         (std::abs(alpha) * abs_sum + std::abs(beta * c0[at]) +
                                          (with_bias ? std::abs(bias[j]) : 0.0));
                  ASSERT_LE(std::abs(c[at] - want), tol)
                      << "m " << m << " n " << n << " k " << k << " ta " << int(ta) << " tb "
                      << int(tb) << " alpha " << alpha << " beta " << beta << " bias " << with_bias
                      << " at " << i << "," << j;
                }
              }
            }
          }
        }
      }
    }
  }
}

// The bound is not loose by orders of magnitude: on k = 512 the worst error reaches a tenth of it.
TEST_P(Bf16GemmTest, TheBoundIsNotVacuous) {
  const int m = 20, n = 40, k = 512;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> uni(0.5f, 1.0f);  // one sign: errors do not cancel in S
  std::vector<float> a(m * k), b(k * n), c(m * n);
  for (float& v : a) v = uni(rng);
  for (float& v : b) v = uni(rng);
  SgemmBf16(Trans::kNo, Trans::kNo, m, n, k, 1.0f, a.data(), k, b.data(), n, 0.0f, c.data(), n);
  double worst = 0;
  const double u = 0x1p-8, gamma = k * 0x1p-24 / (1 - k * 0x1p-24);
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < n; ++j) {
      double exact = 0;
      for (int p = 0; p < k; ++p) exact += double(a[i * k + p]) * b[p * n + j];
      worst = std::max(worst, std::abs(c[i * n + j] - exact) / ((2 * u + u * u + gamma) * exact));
    }
  }
  EXPECT_GT(worst, 0.01);  // the inputs' rounding shows: not a float32 product
  EXPECT_LE(worst, 1.0);
}

// Bf16GemmPackedSerial on bf16 A (read in place, lda wider than k) and a packed B equals SgemmBf16
// on the same values bit for bit: one chain per element whatever the driver.
TEST_P(Bf16GemmTest, PackedSerialEqualsSgemmBf16Bitwise) {
  std::mt19937 rng(7);
  std::normal_distribution<float> normal;
  for (const Trans tb : {Trans::kNo, Trans::kYes}) {
    const int m = 45, n = 70, k = 96, lda16 = k + 8;
    std::vector<float> a(m * k), b(k * n), bias(n), c0(m * n);
    for (float& v : a) v = normal(rng);
    for (float& v : b) v = normal(rng);
    for (float& v : bias) v = normal(rng);
    for (float& v : c0) v = normal(rng);
    std::vector<Bf16> a16(static_cast<std::size_t>(m) * lda16, 0x7FC0);  // NaN in the padding
    for (int i = 0; i < m; ++i) {
      for (int p = 0; p < k; ++p) a16[i * lda16 + p] = FloatToBf16(a[i * k + p]);
    }
    AlignedBuffer<Bf16> packed(Bf16PackedBSize(k, n));
    const int ldb = tb == Trans::kNo ? n : k;
    Bf16PackB(tb, k, n, b.data(), ldb, nullptr, packed.data());
    std::vector<float> got = c0, want = c0;
    Bf16GemmPackedSerial(m, n, k, a16.data(), lda16, packed.data(), 0.25f, got.data(), n,
                         bias.data());
    SgemmBf16(Trans::kNo, tb, m, n, k, 1.0f, a.data(), k, b.data(), ldb, 0.25f, want.data(), n,
              bias.data());
    for (int i = 0; i < m * n; ++i) ASSERT_EQ(Bits(got[i]), Bits(want[i])) << i;
  }
}

// The packed layout (gemm_bf16.h) element by element, B and B^T, with the row scale, and the
// column sums as the documented sequential sum of the packed values.
TEST_P(Bf16GemmTest, PackingFollowsTheDocumentedLayout) {
  std::mt19937 rng(9);
  std::normal_distribution<float> normal;
  for (const Trans tb : {Trans::kNo, Trans::kYes}) {
    for (const bool scaled : {false, true}) {
      const int k = 37, n = 70, ldb = (tb == Trans::kNo ? n : k) + 3;
      std::vector<float> b(static_cast<std::size_t>(tb == Trans::kNo ? k : n) * ldb), scale(k);
      for (float& v : b) v = normal(rng);
      for (float& v : scale) v = 1.0f + normal(rng) * 0.1f;
      AlignedBuffer<Bf16> packed(Bf16PackedBSize(k, n));
      Bf16PackB(tb, k, n, b.data(), ldb, scaled ? scale.data() : nullptr, packed.data());
      const int kp = (k + 1) / 2, panels = (n + 31) / 32;
      ASSERT_EQ(Bf16PackedBSize(k, n), static_cast<std::size_t>(panels) * kp * 64);
      std::vector<float> want_sum(n, 0.0f);
      for (int q = 0; q < panels; ++q) {
        for (int p = 0; p < kp; ++p) {
          for (int j = 0; j < 32; ++j) {
            for (int e = 0; e < 2; ++e) {
              const int row = 2 * p + e, col = q * 32 + j;
              Bf16 want = 0;
              if (row < k && col < n) {
                const float v = tb == Trans::kNo ? b[row * ldb + col] : b[col * ldb + row];
                want = FloatToBf16(scaled ? v * scale[row] : v);
                want_sum[col] += Bf16ToFloat(want);
              }
              ASSERT_EQ(packed[q * kp * 64 + (p * 32 + j) * 2 + e], want)
                  << "tb " << int(tb) << " scaled " << scaled << " pair " << p << " col " << col;
            }
          }
        }
      }
      std::vector<float> sums(n);
      Bf16PackedColumnSums(k, n, packed.data(), sums.data());
      for (int j = 0; j < n; ++j) ASSERT_EQ(Bits(sums[j]), Bits(want_sum[j])) << j;
    }
  }
}

TEST_P(Bf16GemmTest, OneAndTwoThreadsAreBitwiseEqual) {
  const int m = 301, n = 96, k = 128;  // 7.4 MFLOP: above the driver's threading threshold
  std::mt19937 rng(11);
  std::normal_distribution<float> normal;
  std::vector<float> a(m * k), b(k * n), c1(m * n), c2(m * n);
  for (float& v : a) v = normal(rng);
  for (float& v : b) v = normal(rng);
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  SgemmBf16(Trans::kNo, Trans::kNo, m, n, k, 1.0f, a.data(), k, b.data(), n, 0.0f, c1.data(), n);
  omp_set_num_threads(2);
  SgemmBf16(Trans::kNo, Trans::kNo, m, n, k, 1.0f, a.data(), k, b.data(), n, 0.0f, c2.data(), n);
  omp_set_num_threads(saved);
  for (int i = 0; i < m * n; ++i) ASSERT_EQ(Bits(c1[i]), Bits(c2[i])) << i;
}

TEST_P(Bf16GemmTest, NoAllocationAfterTheFirstCall) {
  const int m = 301, n = 96, k = 128;
  std::vector<float> a(m * k, 0.5f), b(k * n, 0.25f), c(m * n), x(1000, 1.5f);
  std::vector<Bf16> x16(1000);
  AlignedBuffer<Bf16> packed(Bf16PackedBSize(k, n));
  const int saved = omp_get_max_threads();
  omp_set_num_threads(2);
  const auto calls = [&] {
    SgemmBf16(Trans::kNo, Trans::kYes, m, n, k, 0.5f, a.data(), k, b.data(), k, 1.0f, c.data(), n);
    Bf16PackB(Trans::kNo, k, n, b.data(), n, nullptr, packed.data());
    Bf16PackB(Trans::kYes, k, n, b.data(), k, nullptr, packed.data());
    FloatsToBf16(x.data(), x.size(), x16.data());
  };
  calls();
  {
    testing::ScopedAllocCounter counter;
    calls();
    EXPECT_EQ(counter.count(), 0);
  }
  omp_set_num_threads(saved);
}

// FloatsToBf16 (vectorised on the native set) is FloatToBf16 on every class of float, at every
// length's tail: ties (to even and odd), NaNs (quiet and signalling, both signs), infinities,
// denormals, zeros of both signs, overflow, and random bit patterns.
TEST_P(Bf16GemmTest, FloatsToBf16IsFloatToBf16OnEveryClassOfFloat) {
  std::vector<float> x = {0.0f,
                          -0.0f,
                          1.0f + 0x1p-8f,
                          1.0f + 3 * 0x1p-8f,
                          -(1.0f + 0x1p-8f),
                          1.0f + 0x1p-8f + 0x1p-20f,
                          std::nanf(""),
                          -std::nanf(""),
                          FromBits(0x7F800001u),
                          FromBits(0xFF812345u),
                          INFINITY,
                          -INFINITY,
                          0x1p-130f,
                          -0x1p-130f,
                          FromBits(0x007FFFFFu),
                          FromBits(0x00000001u),
                          FLT_MIN,
                          -FLT_MIN,
                          FLT_MAX,
                          -FLT_MAX,
                          FromBits(0x7F7F8000u),  // tie just below the overflow
                          65504.0f,
                          1e-30f};
  std::mt19937 rng(13);
  for (int i = 0; i < 2000; ++i) x.push_back(FromBits(static_cast<std::uint32_t>(rng())));
  for (std::size_t n = 0; n <= 70; ++n) {  // every tail length, from the array's start
    std::vector<Bf16> got(n + 1, 0xABCD);
    FloatsToBf16(x.data(), n, got.data());
    for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(got[i], FloatToBf16(x[i])) << n << " " << i;
    ASSERT_EQ(got[n], 0xABCD) << "wrote past n = " << n;
  }
  std::vector<Bf16> got(x.size());
  FloatsToBf16(x.data(), x.size(), got.data());
  for (std::size_t i = 0; i < x.size(); ++i) {
    ASSERT_EQ(got[i], FloatToBf16(x[i])) << i << " bits " << std::hex << Bits(x[i]);
  }
}

// The instruction's arithmetic, seen through a k = 4 product (two pairs; the chain starts at 0):
// per pair the odd product is added first, each sum rounded; denormal inputs read as zero,
// denormal results flushed. Both paths must show it (the emulation follows the instruction).
TEST_P(Bf16GemmTest, APairAddsItsOddProductFirstAndFlushesDenormals) {
  // A = [a0 a1 a2 a3], B = [b0 b1 b2 b3]^T: the chain is ((0 + a1 b1) + a0 b0 + a3 b3) + a2 b2.
  const auto chain = [](std::array<Bf16, 4> a4, std::array<Bf16, 4> b4) {
    alignas(64) Bf16 a[4] = {a4[0], a4[1], a4[2], a4[3]};
    AlignedBuffer<Bf16> packed(Bf16PackedBSize(4, 1));
    std::memset(packed.data(), 0, packed.size() * sizeof(Bf16));
    packed[0] = b4[0];  // pair 0, column 0
    packed[1] = b4[1];
    packed[64] = b4[2];  // pair 1, column 0
    packed[65] = b4[3];
    float c = 0;
    Bf16GemmPackedSerial(1, 1, 4, a, 4, packed.data(), 0.0f, &c, 1);
    return c;
  };
  const Bf16 one = FloatToBf16(1.0f), minus_one = FloatToBf16(-1.0f), zero = 0;
  const Bf16 tiny = FloatToBf16(0x1p-15f);  // tiny * tiny = 2^-30, below 1's half ulp
  // 1, then (even: -1) and (odd: 2^-30): odd first gives (1 + 2^-30) - 1 = 0, even first 2^-30.
  EXPECT_EQ(chain({one, zero, minus_one, tiny}, {one, zero, one, tiny}), 0.0f);
  // 1, then (even: 2^-30) and (odd: -1): odd first gives (1 - 1) + 2^-30, even first 0.
  EXPECT_EQ(chain({one, zero, tiny, minus_one}, {one, zero, tiny, one}), 0x1p-30f);
  // A bf16 denormal input (0x0001) times 2^100 would be 2^-33: read as zero.
  EXPECT_EQ(chain({0x0001, zero, zero, zero}, {FloatToBf16(0x1p100f), zero, zero, zero}), 0.0f);
  // 2^-65 * 2^-65 = 2^-130, a denormal result: flushed to zero of its sign.
  const Bf16 small = FloatToBf16(0x1p-65f), minus_small = FloatToBf16(-0x1p-65f);
  EXPECT_EQ(Bits(chain({small, zero, zero, zero}, {small, zero, zero, zero})), Bits(0.0f));
  // (the negative one last: a later + 0 product would turn -0 into +0)
  EXPECT_EQ(Bits(chain({zero, zero, minus_small, zero}, {zero, zero, small, zero})), Bits(-0.0f));
  // Normal results stay exact: 3 * 0.25 - 2 * 1 = -1.25.
  EXPECT_EQ(chain({FloatToBf16(3.0f), FloatToBf16(-2.0f), zero, zero},
                  {FloatToBf16(0.25f), one, zero, zero}),
            -1.25f);
}

// Where the CPU has the instruction: the native kernel and the emulation agree bit for bit on
// inputs whose products stay normal (every shape edge, every epilogue).
TEST(Bf16NativeTest, AgreesWithTheEmulationBitwise) {
  if (CpuBf16Isas().empty()) GTEST_SKIP() << "this CPU has no AVX512_BF16";
  std::mt19937 rng(17);
  std::normal_distribution<float> normal;
  const Shape shapes[] = {{1, 1, 1}, {14, 32, 2}, {29, 65, 3}, {45, 70, 512}, {130, 33, 96}};
  for (const Shape& s : shapes) {
    for (const Trans tb : {Trans::kNo, Trans::kYes}) {
      const int m = s.m, n = s.n, k = s.k;
      std::vector<float> a(m * k), b(k * n), c0(m * n), bias(n);
      for (float& v : a) v = normal(rng);
      for (float& v : b) v = normal(rng);
      for (float& v : c0) v = normal(rng);
      for (float& v : bias) v = normal(rng);
      const int ldb = tb == Trans::kNo ? n : k;
      std::vector<float> got[2];
      const char* paths[2] = {"native", "emulated"};
      for (int t = 0; t < 2; ++t) {
        ScopedPath path(paths[t]);
        got[t] = c0;
        // beta 0.3, not a power of two: beta * C rounds, so a fused multiply-add would show.
        SgemmBf16(Trans::kNo, tb, m, n, k, 1.0f, a.data(), k, b.data(), ldb, 0.3f, got[t].data(), n,
                  bias.data());
      }
      for (int i = 0; i < m * n; ++i) {
        ASSERT_EQ(Bits(got[0][i]), Bits(got[1][i]))
            << "m " << m << " n " << n << " k " << k << " at " << i << ": native " << got[0][i]
            << ", emulated " << got[1][i];
      }
    }
  }
}

// DFC_KERNELS=avx512 on a bf16 CPU: the set runs, and has no bf16 (the request falls back).
TEST(Bf16NativeTest, TheAvx512SetHasNoBf16) {
  if (!CpuHasIsa(KernelIsa::kAvx512)) GTEST_SKIP() << "this CPU has no AVX-512";
  testing::ScopedIsa scoped(KernelIsa::kAvx512);
  EXPECT_FALSE(Bf16Available());
  EXPECT_EQ(EffectivePrecision(MatmulPrecision::kBf16Inference), MatmulPrecision::kFp32);
  EXPECT_NE(DescribePrecision(MatmulPrecision::kBf16Inference).find("avx512 has no bf16"),
            std::string::npos)
      << DescribePrecision(MatmulPrecision::kBf16Inference);
}

}  // namespace
}  // namespace dfc::nn
