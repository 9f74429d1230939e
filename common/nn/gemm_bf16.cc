// The bf16 GEMM's driver (gemm_bf16.h): packing, the row/column tiling over the active
// micro-kernel (gemm_bf16_kernels.h), and SgemmBf16's general form.
#include "common/nn/gemm_bf16.h"

#include <omp.h>

#include <algorithm>
#include <vector>

#include "common/aligned_buffer.h"
#include "common/check.h"
#include "common/nn/gemm_bf16_kernels.h"
#include "common/nn/matmul_precision.h"

namespace dfc::nn {
namespace gemm_internal {

const Bf16KernelSet& ActiveBf16Kernels() {
#if DFC_X86_KERNELS
  if (!Bf16Emulated()) return Avx512Bf16Kernels();  // only where the active set is avx512_bf16
#endif
  return EmulatedBf16Kernels();
}

}  // namespace gemm_internal

namespace {

using gemm_internal::ActiveBf16Kernels;

int Pairs(int k) { return (k + 1) / 2; }

std::size_t PanelElems(int k) { return static_cast<std::size_t>(Pairs(k)) * 2 * kBf16Nr; }

// op(X)(r, c) of a row-major X stored with leading dimension ld.
inline float At(Trans t, const float* x, int ld, int r, int c) {
  return t == Trans::kNo ? x[static_cast<std::ptrdiff_t>(r) * ld + c]
                         : x[static_cast<std::ptrdiff_t>(c) * ld + r];
}

// Per-thread grow-only buffers: SgemmBf16's converted A rows and packed B, Bf16PackB's staging.
struct Bf16Buffers {
  AlignedBuffer<Bf16> a, b, stage16;
  AlignedBuffer<float> stage;
};
thread_local Bf16Buffers t_buffers;

Bf16* Ensure(AlignedBuffer<Bf16>& buffer, std::size_t size) {
  if (buffer.size() < size) buffer = AlignedBuffer<Bf16>(size);
  return buffer.data();
}
float* Ensure(AlignedBuffer<float>& buffer, std::size_t size) {
  if (buffer.size() < size) buffer = AlignedBuffer<float>(size);
  return buffer.data();
}

// SgemmBf16's row block: this many micro-tiles share one pass over a B panel, which then stays
// in L1 (32 KiB at k = 512) while the block's A rows (112 x 1 KiB at mr 14) stream from L2: the
// shape the fused ODE's row blocks have (gemm_bf16.h).
constexpr int kTilesPerBlock = 8;

}  // namespace

void FloatsToBf16(const float* x, std::size_t n, Bf16* out) {
  ActiveBf16Kernels().convert(x, n, out);
}

std::size_t Bf16PackedBSize(int k, int n) {
  if (k <= 0 || n <= 0) return 0;
  const std::size_t panels = (n + kBf16Nr - 1) / kBf16Nr;
  return panels * PanelElems(k);  // 64 elements per pair: whole cache lines
}

void Bf16PackB(Trans tb, int k, int n, const float* b, int ldb, const float* row_scale,
               Bf16* packed) {
  if (k <= 0 || n <= 0) return;
  const int kp = Pairs(k), ka = 2 * kp;
  const int panels = (n + kBf16Nr - 1) / kBf16Nr;
  const std::size_t panel_elems = PanelElems(k);
  if (tb == Trans::kNo) {
    // Row pair (2p, 2p + 1) of B, one panel's 32 columns at a time: scaled into the staging rows,
    // converted (vectorised), then interleaved into the pair layout.
    float* stage = Ensure(t_buffers.stage, 2 * kBf16Nr);
    Bf16* stage16 = Ensure(t_buffers.stage16, 2 * kBf16Nr);
    for (int p = 0; p < kp; ++p) {
      for (int q = 0; q < panels; ++q) {
        const int j0 = q * kBf16Nr, cols = std::min(kBf16Nr, n - j0);
        for (int e = 0; e < 2; ++e) {
          const int row = 2 * p + e;
          float* out = stage + e * kBf16Nr;
          if (row < k) {
            const float* in = b + static_cast<std::ptrdiff_t>(row) * ldb + j0;
            const float s = row_scale != nullptr ? row_scale[row] : 1.0f;
            if (row_scale != nullptr) {
              for (int j = 0; j < cols; ++j) out[j] = in[j] * s;
            } else {
              for (int j = 0; j < cols; ++j) out[j] = in[j];
            }
            for (int j = cols; j < kBf16Nr; ++j) out[j] = 0.0f;
          } else {
            for (int j = 0; j < kBf16Nr; ++j) out[j] = 0.0f;
          }
        }
        FloatsToBf16(stage, 2 * kBf16Nr, stage16);
        Bf16* dst = packed + q * panel_elems + static_cast<std::size_t>(p) * 2 * kBf16Nr;
        for (int j = 0; j < kBf16Nr; ++j) {
          dst[2 * j] = stage16[j];
          dst[2 * j + 1] = stage16[kBf16Nr + j];
        }
      }
    }
    return;
  }
  // B^T: column j of op(B) is row j of the stored matrix, its pairs adjacent: converted whole
  // (scaled, padded to whole pairs), then its pair words scattered to their panel rows.
  float* stage = Ensure(t_buffers.stage, static_cast<std::size_t>(ka));
  Bf16* stage16 = Ensure(t_buffers.stage16, static_cast<std::size_t>(ka));
  for (int col = 0; col < panels * kBf16Nr; ++col) {
    Bf16* dst = packed + (col / kBf16Nr) * panel_elems + 2 * (col % kBf16Nr);
    if (col >= n) {
      for (int p = 0; p < kp; ++p) dst[p * 2 * kBf16Nr] = dst[p * 2 * kBf16Nr + 1] = 0;
      continue;
    }
    const float* in = b + static_cast<std::ptrdiff_t>(col) * ldb;
    if (row_scale != nullptr) {
      for (int p = 0; p < k; ++p) stage[p] = in[p] * row_scale[p];
    } else {
      for (int p = 0; p < k; ++p) stage[p] = in[p];
    }
    if (ka > k) stage[k] = 0.0f;
    FloatsToBf16(stage, static_cast<std::size_t>(ka), stage16);
    for (int p = 0; p < kp; ++p) {
      dst[static_cast<std::size_t>(p) * 2 * kBf16Nr] = stage16[2 * p];
      dst[static_cast<std::size_t>(p) * 2 * kBf16Nr + 1] = stage16[2 * p + 1];
    }
  }
}

void Bf16PackedColumnSums(int k, int n, const Bf16* packed, float* colsum) {
  const int kp = Pairs(k);
  const int panels = (n + kBf16Nr - 1) / kBf16Nr;
  // Per column the same sequential sum over p (even element, then odd); the panel's 32 columns
  // side by side, so the loop over them vectorises.
  for (int q = 0; q < panels; ++q) {
    const Bf16* panel = packed + q * PanelElems(k);
    float s[kBf16Nr] = {};
    for (int p = 0; p < kp; ++p) {
      const Bf16* pair = panel + static_cast<std::size_t>(p) * 2 * kBf16Nr;
      for (int j = 0; j < kBf16Nr; ++j) {
        s[j] += Bf16ToFloat(pair[2 * j]);
        s[j] += Bf16ToFloat(pair[2 * j + 1]);
      }
    }
    const int cols = std::min(kBf16Nr, n - q * kBf16Nr);
    for (int j = 0; j < cols; ++j) colsum[q * kBf16Nr + j] = s[j];
  }
}

void Bf16GemmPackedSerial(int m, int n, int k, const Bf16* a, int lda, const Bf16* packed,
                          float beta, float* c, int ldc, const float* bias) {
  if (m <= 0 || n <= 0) return;
  DFC_CHECK(k % 2 == 0 && lda % 2 == 0)
      << "Bf16GemmPackedSerial needs k and lda even (A is read in pairs): k " << k << ", lda "
      << lda;
  const gemm_internal::Bf16KernelSet& ks = ActiveBf16Kernels();
  const int kp = k / 2;
  const int panels = (n + kBf16Nr - 1) / kBf16Nr;
  for (int q = 0; q < panels; ++q) {
    const int j0 = q * kBf16Nr;
    const int cols = std::min(kBf16Nr, n - j0);
    const Bf16* panel = packed + q * PanelElems(k);
    for (int i0 = 0; i0 < m; i0 += ks.mr) {
      const int rows = std::min(ks.mr, m - i0);
      ks.micro(kp, a + static_cast<long>(i0) * lda, lda, panel, rows, cols, beta,
               bias != nullptr ? bias + j0 : nullptr, c + static_cast<long>(i0) * ldc + j0, ldc);
    }
  }
}

void SgemmBf16(Trans ta, Trans tb, int m, int n, int k, float alpha, const float* a, int lda,
               const float* b, int ldb, float beta, float* c, int ldc, const float* bias) {
  if (m <= 0 || n <= 0) return;
  const int kp = Pairs(k), ka = 2 * kp;  // A's rows padded to whole pairs
  // B packed once (by this thread), shared by the row blocks.
  Bf16* packed = Ensure(t_buffers.b, std::max<std::size_t>(Bf16PackedBSize(std::max(k, 1), n), 1));
  if (k > 0) Bf16PackB(tb, k, n, b, ldb, nullptr, packed);
  const int mr = ActiveBf16Kernels().mr * kTilesPerBlock;  // rows per block
  const int blocks = (m + mr - 1) / mr;
  const double flops = 2.0 * m * n * k;
  const int threads = omp_in_parallel() || flops < 1.0e6 ? 1 : omp_get_max_threads();
  const auto block = [&](int blk, Bf16* rows16) {
    const int i0 = blk * mr, rows = std::min(mr, m - i0);
    for (int r = 0; r < rows; ++r) {
      Bf16* row16 = rows16 + static_cast<std::size_t>(r) * ka;
      if (ta == Trans::kNo) {
        FloatsToBf16(a + static_cast<std::ptrdiff_t>(i0 + r) * lda, static_cast<std::size_t>(k),
                     row16);
      } else {
        for (int p = 0; p < k; ++p) row16[p] = FloatToBf16(At(ta, a, lda, i0 + r, p));
      }
      if (ka > k) row16[k] = 0;
    }
    float* cb = c + static_cast<long>(i0) * ldc;
    if (k == 0) {
      for (int r = 0; r < rows; ++r) {
        for (int j = 0; j < n; ++j) {
          float v = beta != 0.0f ? beta * cb[static_cast<long>(r) * ldc + j] : 0.0f;
          if (bias != nullptr) v += bias[j];
          cb[static_cast<long>(r) * ldc + j] = v;
        }
      }
      return;
    }
    if (alpha == 1.0f) {
      Bf16GemmPackedSerial(rows, n, ka, rows16, ka, packed, beta, cb, ldc, bias);
      return;
    }
    // alpha != 1: the product first, then alpha * AB + beta * C + bias per element.
    float* tmp = reinterpret_cast<float*>(rows16 + static_cast<std::size_t>(mr) * ka + 32);
    Bf16GemmPackedSerial(rows, n, ka, rows16, ka, packed, 0.0f, tmp, n, nullptr);
    for (int r = 0; r < rows; ++r) {
      for (int j = 0; j < n; ++j) {
        float& out = cb[static_cast<long>(r) * ldc + j];
        float v = alpha * tmp[static_cast<std::size_t>(r) * n + j];
        if (beta != 0.0f) v += beta * out;
        if (bias != nullptr) v += bias[j];
        out = v;
      }
    }
  };
  // Per thread: a block's mr rows of A in bf16, then (alpha != 1) mr x n floats.
  const std::size_t scratch =
      static_cast<std::size_t>(mr) * ka + 32 + 2 * static_cast<std::size_t>(mr) * n;
#pragma omp parallel num_threads(threads) if (threads > 1)
  {
    Bf16* rows16 = Ensure(t_buffers.a, scratch);
#pragma omp for schedule(static)
    for (int blk = 0; blk < blocks; ++blk) block(blk, rows16);
  }
}

std::string Bf16KernelName() { return ActiveBf16Kernels().name; }

int Bf16RowUnit() { return ActiveBf16Kernels().mr; }

}  // namespace dfc::nn
