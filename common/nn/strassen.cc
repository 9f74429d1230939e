#include "common/nn/strassen.h"

#include "common/check.h"
#include "common/nn/gemm.h"

namespace dfc::nn {
namespace {

// The seven B combinations, each s1 * B[r1][c1] + s2 * B[r2][c2] over half blocks (r, c in {0, 1};
// s2 == 0: one block), in the order M1..M7 of the header.
struct Combination {
  int r1, c1;
  float s1;
  int r2, c2;
  float s2;
};
constexpr Combination kB[7] = {
    {0, 0, 1, 1, 1, 1},   // B11 + B22
    {0, 0, 1, 0, 0, 0},   // B11
    {0, 1, 1, 1, 1, -1},  // B12 - B22
    {1, 0, 1, 0, 0, -1},  // B21 - B11
    {1, 1, 1, 0, 0, 0},   // B22
    {0, 0, 1, 0, 1, 1},   // B11 + B12
    {1, 0, 1, 1, 1, 1},   // B21 + B22
};

}  // namespace

bool StrassenPays(int width) { return width % 32 == 0 && width >= 256; }

std::size_t StrassenFormSize(int k, int n) { return SgemmPackedBSize(k / 2, n / 2); }

std::size_t StrassenPackedBSize(int k, int n) { return 7 * StrassenFormSize(k, n); }

std::size_t StrassenPackScratchSize(int k, int n) {
  return static_cast<std::size_t>(k / 2) * static_cast<std::size_t>(n / 2);
}

void StrassenPackB(int k, int n, const float* b, int ldb, const float* row_scale, float* packed,
                   float* scratch) {
  DFC_CHECK(k % 2 == 0 && n % 2 == 0) << "Strassen B of " << k << " x " << n << " (needs even)";
  const int k2 = k / 2, n2 = n / 2;
  const std::size_t slot = StrassenFormSize(k, n);
  for (int q = 0; q < 7; ++q) {
    const Combination& cb = kB[q];
    for (int p = 0; p < k2; ++p) {
      const int p1 = p + cb.r1 * k2, p2 = p + cb.r2 * k2;
      const float s1 = cb.s1 * (row_scale != nullptr ? row_scale[p1] : 1.0f);
      const float s2 = cb.s2 * (row_scale != nullptr ? row_scale[p2] : 1.0f);
      const float* b1 = b + static_cast<std::size_t>(p1) * ldb + cb.c1 * n2;
      const float* b2 = b + static_cast<std::size_t>(p2) * ldb + cb.c2 * n2;
      float* d = scratch + static_cast<std::size_t>(p) * n2;
      if (cb.s2 == 0) {
        for (int j = 0; j < n2; ++j) d[j] = s1 * b1[j];
      } else {
        for (int j = 0; j < n2; ++j) d[j] = s1 * b1[j] + s2 * b2[j];
      }
    }
    SgemmPackB(Trans::kNo, k2, n2, scratch, n2, packed + q * slot);
  }
}

}  // namespace dfc::nn
