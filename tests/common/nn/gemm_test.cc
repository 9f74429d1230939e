// Sgemm (the fast float kernel) against GemmReference over every transpose combination and shapes
// that hit the micro-kernel's edges; the MLP's large hot shapes spot-checked in double; bitwise
// determinism across thread counts; beta == 0 with NaN in C; single-threaded use inside a parallel
// region; no heap allocation once warmed up. Every test runs on each kernel set this CPU has
// (tests/support/isa_test.h).
#include "common/nn/gemm.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "common/aligned_buffer.h"
#include "common/nn/gemm_kernels.h"
#include "common/rng.h"
#include "tests/support/alloc_counter.h"
#include "tests/support/isa_test.h"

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
        ASSERT_TRUE(std::isnan(c_fast[i * ldc + j]))
            << "padding written at (" << i << "," << j << ")";
      } else {
        ASSERT_EQ(c_fast[i * ldc + j], c0[i * ldc + j])
            << "padding written at (" << i << "," << j << ")";
      }
    }
  }
}

void RunReferenceSuite() {
  const Shape shapes[] = {{1, 1, 1},       {1, 512, 37},  {2, 70, 33},   {4, 100, 20},
                          {5, 40, 16},     {3, 5, 7},     {14, 32, 64},  {15, 33, 65},
                          {29, 17, 300},   {256, 39, 8},  {100, 1, 512}, {64, 64, 1},
                          {257, 130, 513}, {200, 8, 600}, {30, 700, 40}};
  for (Trans ta : {Trans::kNo, Trans::kYes}) {
    for (Trans tb : {Trans::kNo, Trans::kYes}) {
      for (const Shape& s : shapes) {
        ExpectMatchesReference(ta, tb, s, 1.0f, 0.0f, false);
        ExpectMatchesReference(ta, tb, s, 0.5f, 1.0f, true);
        ExpectMatchesReference(ta, tb, s, -1.5f, 0.25f, true);
      }
    }
  }
}

class GemmTest : public testing::IsaTest {};
DFC_ISA_TEST_SUITE(GemmTest);

TEST_P(GemmTest, MatchesReferenceForAllTransposesAndEdgeShapes) {
  // The set under test is the one that runs (its name leads the kernel's).
  EXPECT_EQ(SgemmKernelName().rfind(KernelIsaName(isa()), 0), 0u) << SgemmKernelName();
  RunReferenceSuite();
}

TEST_P(GemmTest, KZeroScalesAndAddsBias) {
  std::vector<float> c = {1, 2, 3, 4}, bias = {10, 20};
  Sgemm(Trans::kNo, Trans::kNo, 2, 2, 0, 1.0f, nullptr, 1, nullptr, 2, 0.5f, c.data(), 2,
        bias.data());
  EXPECT_EQ(c, (std::vector<float>{10.5f, 21.0f, 11.5f, 22.0f}));
}

// Random matrices for op(A) m x k and op(B) k x n with tight leading dimensions.
struct Operands {
  Operands(Trans ta_in, Trans tb_in, int m_in, int n_in, int k_in, std::uint64_t seed)
      : ta(ta_in),
        tb(tb_in),
        m(m_in),
        n(n_in),
        k(k_in),
        lda(ta == Trans::kNo ? k : m),
        ldb(tb == Trans::kNo ? n : k),
        a(static_cast<std::size_t>(m) * k),
        b(static_cast<std::size_t>(k) * n),
        c(static_cast<std::size_t>(m) * n),
        bias(n) {
    Rng rng(seed);
    for (auto& x : a) x = static_cast<float>(rng.Normal());
    for (auto& x : b) x = static_cast<float>(rng.Normal());
    for (auto& x : c) x = static_cast<float>(rng.Normal());
    for (auto& x : bias) x = static_cast<float>(rng.Normal());
  }
  float A(int i, int p) const { return ta == Trans::kNo ? a[i * lda + p] : a[p * lda + i]; }
  float B(int p, int j) const { return tb == Trans::kNo ? b[p * ldb + j] : b[j * ldb + p]; }
  // out = alpha * op(A) op(B) + beta * c_in + bias into `out` (same layout as c).
  void Run(float alpha, float beta, bool with_bias, std::vector<float>& out) const {
    Sgemm(ta, tb, m, n, k, alpha, a.data(), lda, b.data(), ldb, beta, out.data(), n,
          with_bias ? bias.data() : nullptr);
  }
  Trans ta, tb;
  int m, n, k, lda, ldb;
  std::vector<float> a, b, c, bias;
};

// The MLP's hot shapes at full size (13056 rows): forward, input gradient, weight gradient
// (k = 13056, beta = 1), each spot-checked on a sample of entries against a double dot product.
TEST_P(GemmTest, LargeHotShapesMatchDoubleOnSampledEntries) {
  struct Case {
    Trans ta, tb;
    int m, n, k;
    float beta;
    bool bias;
  };
  const Case cases[] = {{Trans::kNo, Trans::kNo, 13056, 512, 512, 0.0f, true},
                        {Trans::kNo, Trans::kYes, 13056, 512, 512, 0.0f, false},
                        {Trans::kYes, Trans::kNo, 512, 512, 13056, 1.0f, false},
                        {Trans::kNo, Trans::kNo, 13056, 512, 39, 0.0f, true},
                        {Trans::kNo, Trans::kNo, 13056, 8, 512, 0.0f, true},
                        {Trans::kNo, Trans::kNo, 13056, 1, 512, 0.0f, true},
                        {Trans::kYes, Trans::kNo, 512, 8, 13056, 1.0f, false}};
  for (const Case& cs : cases) {
    const Operands op(cs.ta, cs.tb, cs.m, cs.n, cs.k, 99 + cs.m + cs.n + cs.k);
    std::vector<float> out = op.c;
    if (cs.beta == 0.0f) std::fill(out.begin(), out.end(), std::nanf(""));
    op.Run(1.0f, cs.beta, cs.bias, out);
    Rng rng(7);
    const double tol = 2e-6 * std::sqrt(static_cast<double>(cs.k)) * (1.0 + std::sqrt(cs.k));
    for (int s = 0; s < 2000; ++s) {
      // Corners and edges first, then random entries.
      int i = static_cast<int>(rng.Next() % cs.m), j = static_cast<int>(rng.Next() % cs.n);
      if (s < 4) {
        i = (s & 1) ? cs.m - 1 : 0;
        j = (s & 2) ? cs.n - 1 : 0;
      }
      double acc = 0;
      for (int p = 0; p < cs.k; ++p) acc += static_cast<double>(op.A(i, p)) * op.B(p, j);
      if (cs.beta != 0.0f) acc += cs.beta * static_cast<double>(op.c[i * cs.n + j]);
      if (cs.bias) acc += op.bias[j];
      ASSERT_NEAR(out[i * cs.n + j], acc, tol)
          << "at (" << i << "," << j << ") m=" << cs.m << " n=" << cs.n << " k=" << cs.k;
    }
  }
}

// Restores the OpenMP thread count a test changed.
class ThreadCountGuard {
 public:
  ThreadCountGuard() : saved_(omp_get_max_threads()) {}
  ~ThreadCountGuard() { omp_set_num_threads(saved_); }

 private:
  int saved_;
};

TEST_P(GemmTest, BitwiseIdenticalForOneAndTwoThreads) {
  ThreadCountGuard guard;
  const Shape shapes[] = {{3000, 512, 512}, {256, 512, 512}, {2, 512, 512},  {1, 512, 37},
                          {40, 512, 512},   {300, 8, 512},   {300, 1, 512},  {777, 130, 39},
                          {512, 512, 3000}, {512, 8, 3000},  {20, 600, 1000}};
  for (Trans ta : {Trans::kNo, Trans::kYes}) {
    for (Trans tb : {Trans::kNo, Trans::kYes}) {
      for (const Shape& s : shapes) {
        const Operands op(ta, tb, s.m, s.n, s.k, 5 + s.m + s.n);
        std::vector<float> one = op.c, two = op.c;
        omp_set_num_threads(1);
        op.Run(0.75f, 1.0f, true, one);
        omp_set_num_threads(2);
        op.Run(0.75f, 1.0f, true, two);
        ASSERT_EQ(std::memcmp(one.data(), two.data(), one.size() * sizeof(float)), 0)
            << "m=" << s.m << " n=" << s.n << " k=" << s.k << " ta=" << (ta == Trans::kYes)
            << " tb=" << (tb == Trans::kYes);
      }
    }
  }
}

// The pre-packed B path against Sgemm: bitwise equal for m > 4 (several k blocks, ragged n, the
// narrow dot-kernel case, beta 0 and 1, B transposed or not), whatever the row split of the calls
// and however many shares the packing was done in.
TEST_P(GemmTest, PackedSerialEqualsSgemmBitwise) {
  const Shape shapes[] = {{5, 512, 512}, {300, 130, 39},  {140, 8, 512},
                          {97, 1, 600},  {113, 600, 700}, {29, 33, 1}};
  {
    for (Trans tb : {Trans::kNo, Trans::kYes}) {
      for (const Shape& s : shapes) {
        for (const float beta : {0.0f, 1.0f}) {
          const Operands op(Trans::kNo, tb, s.m, s.n, s.k, 17 + s.m + s.k);
          std::vector<float> want = op.c, got = op.c;
          op.Run(1.0f, beta, true, want);
          AlignedBuffer<float> packed(SgemmPackedBSize(s.k, s.n));
          const int parts = 1 + (s.m % 3);
          for (int part = 0; part < parts; ++part) {
            SgemmPackB(tb, s.k, s.n, op.b.data(), op.ldb, packed.data(), part, parts);
          }
          // Rows in two uneven calls, split at a micro-tile boundary (as the fused MLP path splits
          // them): no row's result may depend on which call computed it.
          const int unit = SgemmRowUnit();
          const int split = std::min(s.m, (s.m / 3 + unit - 1) / unit * unit);
          SgemmPackedSerial(split, s.n, s.k, op.a.data(), op.lda, packed.data(), beta, got.data(),
                            s.n, op.bias.data());
          if (split < s.m) {
            SgemmPackedSerial(s.m - split, s.n, s.k, op.a.data() + split * op.lda, op.lda,
                              packed.data(), beta, got.data() + split * s.n, s.n, op.bias.data());
          }
          ASSERT_EQ(std::memcmp(want.data(), got.data(), want.size() * sizeof(float)), 0)
              << "m=" << s.m << " n=" << s.n << " k=" << s.k << " tb=" << (tb == Trans::kYes)
              << " beta=" << beta;
        }
      }
    }
  }
}

// The AVX-512 kernels read A in place: with a row stride above k (IntegrateEuler's first layer
// reads the conditioning columns of wider input rows) the tile's rows must still come from the
// right places. Against Sgemm, which packs A.
TEST_P(GemmTest, PackedSerialReadsAWithARowStrideAboveK) {
  const int m = 61, n = 70, k = 37, lda = 45;
  Rng rng(23);
  std::vector<float> a(static_cast<std::size_t>(m) * lda), b(static_cast<std::size_t>(k) * n);
  for (auto& x : a) x = static_cast<float>(rng.Normal());
  for (auto& x : b) x = static_cast<float>(rng.Normal());
  std::vector<float> want(static_cast<std::size_t>(m) * n), got(want.size(), 7.0f);
  Sgemm(Trans::kNo, Trans::kNo, m, n, k, 1.0f, a.data(), lda, b.data(), n, 0.0f, want.data(), n);
  AlignedBuffer<float> packed(SgemmPackedBSize(k, n));
  SgemmPackB(Trans::kNo, k, n, b.data(), n, packed.data());
  SgemmPackedSerial(m, n, k, a.data(), lda, packed.data(), 0.0f, got.data(), n);
  EXPECT_EQ(std::memcmp(want.data(), got.data(), want.size() * sizeof(float)), 0);
}

TEST_P(GemmTest, RunsSingleThreadedInsideParallelRegion) {
  ThreadCountGuard guard;
  omp_set_num_threads(2);
  const Operands op(Trans::kNo, Trans::kNo, 300, 200, 100, 11);
  std::vector<float> expected = op.c;
  op.Run(1.0f, 0.0f, true, expected);
  std::vector<std::vector<float>> outs(2, op.c);
#pragma omp parallel num_threads(2)
  {
    const int t = omp_get_thread_num();
    if (t < 2) op.Run(1.0f, 0.0f, true, outs[t]);
  }
  for (const auto& out : outs) EXPECT_EQ(out, expected);
}

TEST_P(GemmTest, NoHeapAllocationInSteadyState) {
  ThreadCountGuard guard;
  struct Case {
    Trans ta, tb;
    int m, n, k;
  };
  const Case cases[] = {
      {Trans::kNo, Trans::kNo, 1000, 512, 512},  {Trans::kNo, Trans::kYes, 1000, 512, 512},
      {Trans::kYes, Trans::kNo, 512, 512, 2000}, {Trans::kNo, Trans::kNo, 1, 512, 37},
      {Trans::kNo, Trans::kNo, 40, 512, 512},    {Trans::kNo, Trans::kNo, 1000, 8, 512},
      {Trans::kNo, Trans::kNo, 1000, 1, 512},    {Trans::kYes, Trans::kNo, 512, 8, 2000}};
  for (int threads : {1, 2}) {
    omp_set_num_threads(threads);
    for (const Case& cs : cases) {
      const Operands op(cs.ta, cs.tb, cs.m, cs.n, cs.k, 3);
      std::vector<float> out = op.c;
      op.Run(1.0f, 1.0f, true, out);  // warm-up: packing buffers, OpenMP team
      testing::ScopedAllocCounter counter;
      for (int rep = 0; rep < 3; ++rep) op.Run(1.0f, 1.0f, true, out);
      EXPECT_EQ(counter.count(), 0)
          << "threads=" << threads << " m=" << cs.m << " n=" << cs.n << " k=" << cs.k;
    }
  }
}

}  // namespace
}  // namespace dfc::nn
