// Sgemm's AVX-512 kernel set: gemm_simd.h's kernels on simd::Avx512 with a 14x32 tile, and
// transposing packers of its own (16 x 16 blocks through registers). Compiled with -mavx512f/dq/
// bw/vl -mfma (common/CMakeLists.txt) in every build; gemm.cc calls into it only when the active
// set (isa.h) is avx512, which needs a CPU that has it.
#include <immintrin.h>

#include "common/nn/gemm_kernels.h"
#include "common/nn/gemm_simd.h"
#include "common/nn/simd_avx512.h"

namespace dfc::nn::gemm_internal {
namespace avx512 {
namespace {

constexpr int kMr = 14;
constexpr int kNr = 32;
using V = simd::Avx512;

// Lanes [0, count) set, count clamped to [0, 16].
inline __mmask16 LaneMask(int count) { return V::First(count); }

// In-register transpose of a 16 x 16 block: on return r[j] holds column j of the input rows.
// Three shuffle stages (unpack ps, unpack pd, two 128-bit lane shuffles), 64 shuffles in all.
inline void Transpose16(__m512 r[16]) {
  __m512 t[16], u[16];
  for (int i = 0; i < 8; ++i) {
    t[2 * i] = _mm512_unpacklo_ps(r[2 * i], r[2 * i + 1]);
    t[2 * i + 1] = _mm512_unpackhi_ps(r[2 * i], r[2 * i + 1]);
  }
  // u[4i + c], 128-bit lane L: rows 4i..4i+3 at column 4L + c.
  for (int i = 0; i < 4; ++i) {
    const __m512d t0 = _mm512_castps_pd(t[4 * i]), t1 = _mm512_castps_pd(t[4 * i + 1]);
    const __m512d t2 = _mm512_castps_pd(t[4 * i + 2]), t3 = _mm512_castps_pd(t[4 * i + 3]);
    u[4 * i + 0] = _mm512_castpd_ps(_mm512_unpacklo_pd(t0, t2));
    u[4 * i + 1] = _mm512_castpd_ps(_mm512_unpackhi_pd(t0, t2));
    u[4 * i + 2] = _mm512_castpd_ps(_mm512_unpacklo_pd(t1, t3));
    u[4 * i + 3] = _mm512_castpd_ps(_mm512_unpackhi_pd(t1, t3));
  }
  // For each c, a 4 x 4 transpose of 128-bit lanes across u[c], u[4 + c], u[8 + c], u[12 + c].
  for (int c = 0; c < 4; ++c) {
    const __m512 v0 = _mm512_shuffle_f32x4(u[c], u[4 + c], 0x44);
    const __m512 v1 = _mm512_shuffle_f32x4(u[c], u[4 + c], 0xEE);
    const __m512 v2 = _mm512_shuffle_f32x4(u[8 + c], u[12 + c], 0x44);
    const __m512 v3 = _mm512_shuffle_f32x4(u[8 + c], u[12 + c], 0xEE);
    r[c] = _mm512_shuffle_f32x4(v0, v2, 0x88);
    r[4 + c] = _mm512_shuffle_f32x4(v0, v2, 0xDD);
    r[8 + c] = _mm512_shuffle_f32x4(v1, v3, 0x88);
    r[12 + c] = _mm512_shuffle_f32x4(v1, v3, 0xDD);
  }
}

// Packs `rows` (<= 16) source rows of `len` contiguous floats each (row i at src + i * ld) into
// out[p * stride + i] for p < len, i < width (width <= 16; rows past `rows` are zero), i.e. a
// transposing copy 16 columns at a time through Transpose16. This is the packing of op(A) for
// A not transposed (width 14, stride 14) and of op(B) for B transposed (width 16, stride 32).
void PackTransposed(const float* src, long ld, int rows, int len, int width, int stride,
                    float* out) {
  const __mmask16 out_mask = LaneMask(width);
  for (int p0 = 0; p0 < len; p0 += 16) {
    const int cols = len - p0 < 16 ? len - p0 : 16;
    const __mmask16 in_mask = LaneMask(cols);
    __m512 r[16];
    for (int i = 0; i < 16; ++i) {
      r[i] = i < rows ? _mm512_maskz_loadu_ps(in_mask, src + i * ld + p0) : _mm512_setzero_ps();
    }
    Transpose16(r);
    float* dst = out + static_cast<long>(p0) * stride;
    for (int j = 0; j < cols; ++j) _mm512_mask_storeu_ps(dst + j * stride, out_mask, r[j]);
  }
}

void PackARows(const float* a, int lda, int rows, int kc, float* out) {
  PackTransposed(a, lda, rows, kc, kMr, kMr, out);
}

void PackBCols(const float* b, int ldb, int cols, int kc, float* out) {
  PackTransposed(b, ldb, cols < 16 ? cols : 16, kc, 16, kNr, out);
  PackTransposed(b + 16L * ldb, ldb, cols - 16, kc, 16, kNr, out + 16);
}

}  // namespace

// The 14x32 tile: 28 zmm accumulators (14 rows x 2 vectors), 2 for the B row, and the A values
// broadcast straight from memory into the FMAs (vfmadd231ps zmm, zmm, m32{1to16}), so each k step
// is 2 vector loads + 14 broadcast loads for 28 FMAs: FMA-bound on Zen 5 (2 FMA and 2 or more
// loads per cycle), and 28 independent chains cover the 4-cycle FMA latency 3.5 times over.
const KernelSet& Kernels() {
  using namespace simd_kernels;
  static constexpr KernelSet kSet{
      .name = "avx512 14x32",
      .mr = kMr,
      .nr = kNr,
      .micro = &Micro<V, kMr, 2>,
      .small_m = &SmallM<V>,
      .pack_a_rows = &PackARows,
      .pack_b_cols = &PackBCols,
      .small_n_dot = &SmallNDot<V>,
      .small_n_outer = &SmallNOuter<V>,
      .micro_direct = &MicroDirect<V, kMr, 2>,
      // Measured on Zen 5 (gemm.cc's notes): KC 512 (a 512-wide layer in one k block), MC 336,
      // NC 2048 (every layer width in one panel); 8 tiles = 112 rows per fused block (224 KiB
      // per 512-wide activation; 4 to 16 tiles within noise).
      .kc = 512,
      .mc = 336,
      .nc = 2048,
      .fused_panels = 8,
  };
  return kSet;
}

}  // namespace avx512

const KernelSet& Avx512Kernels() { return avx512::Kernels(); }

}  // namespace dfc::nn::gemm_internal
