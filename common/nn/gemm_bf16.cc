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
  // TODO(bf16 kernels): Avx512Bf16Kernels() when !Bf16Emulated(), once that set exists.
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

// Per-thread grow-only buffers of SgemmBf16 (the converted A rows, the packed B).
struct Bf16Buffers {
  AlignedBuffer<Bf16> a, b;
};
thread_local Bf16Buffers t_buffers;

Bf16* Ensure(AlignedBuffer<Bf16>& buffer, std::size_t size) {
  if (buffer.size() < size) buffer = AlignedBuffer<Bf16>(size);
  return buffer.data();
}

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
  const int kp = Pairs(k);
  const int panels = (n + kBf16Nr - 1) / kBf16Nr;
  for (int q = 0; q < panels; ++q) {
    Bf16* panel = packed + q * PanelElems(k);
    for (int p = 0; p < kp; ++p) {
      for (int j = 0; j < kBf16Nr; ++j) {
        const int col = q * kBf16Nr + j;
        for (int e = 0; e < 2; ++e) {
          const int row = 2 * p + e;
          float v = 0.0f;
          if (col < n && row < k) {
            v = At(tb, b, ldb, row, col);
            if (row_scale != nullptr) v *= row_scale[row];
          }
          panel[(static_cast<std::size_t>(p) * kBf16Nr + j) * 2 + e] = FloatToBf16(v);
        }
      }
    }
  }
}

void Bf16PackedColumnSums(int k, int n, const Bf16* packed, float* colsum) {
  const int kp = Pairs(k);
  for (int col = 0; col < n; ++col) {
    const Bf16* panel = packed + (col / kBf16Nr) * PanelElems(k);
    const int j = col % kBf16Nr;
    float s = 0.0f;
    for (int p = 0; p < kp; ++p) {
      const Bf16* pair = panel + (static_cast<std::size_t>(p) * kBf16Nr + j) * 2;
      s += Bf16ToFloat(pair[0]);
      s += Bf16ToFloat(pair[1]);
    }
    colsum[col] = s;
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
  const int mr = ActiveBf16Kernels().mr;
  const int blocks = (m + mr - 1) / mr;
  const double flops = 2.0 * m * n * k;
  const int threads = omp_in_parallel() || flops < 1.0e6 ? 1 : omp_get_max_threads();
  const auto block = [&](int blk, Bf16* rows16) {
    const int i0 = blk * mr, rows = std::min(mr, m - i0);
    for (int r = 0; r < rows; ++r) {
      for (int p = 0; p < ka; ++p) {
        rows16[static_cast<std::size_t>(r) * ka + p] =
            p < k ? FloatToBf16(At(ta, a, lda, i0 + r, p)) : Bf16{0};
      }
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
  // Per thread: mr rows of A in bf16, then (alpha != 1) mr x n floats.
  const std::size_t scratch = static_cast<std::size_t>(mr) * ka + 32 + 2 * static_cast<std::size_t>(mr) * n;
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
