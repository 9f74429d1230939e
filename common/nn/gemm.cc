// Sgemm's driver: the kernel set's dispatch (isa.h), BLIS-style blocking and packing, OpenMP
// threading over blocks of C, per-thread packing buffers. The kernels are the sets' own files.
#include "common/nn/gemm.h"

#include <omp.h>

#include <algorithm>
#include <cstddef>
#include <cstring>

#include "common/aligned_buffer.h"
#include "common/check.h"
#include "common/nn/gemm_kernels.h"

namespace dfc::nn {
namespace gemm_internal {
namespace {

// The kernel set in use, with SetBlocking's overrides: one copy per set, made at the first call.
struct EffectiveSets {
  KernelSet sets[kKernelIsaCount];
};

EffectiveSets& Effective() {
  static EffectiveSets effective = [] {
    EffectiveSets e;
    for (int i = 0; i < kKernelIsaCount; ++i) e.sets[i] = KernelsFor(static_cast<KernelIsa>(i));
    return e;
  }();
  return effective;
}

}  // namespace

const KernelSet& KernelsFor(KernelIsa isa) {
#if DFC_X86_KERNELS
  switch (Fp32Isa(isa)) {
    case KernelIsa::kAvx512Bf16:  // Fp32Isa maps it to avx512
    case KernelIsa::kAvx512:
      return Avx512Kernels();
    case KernelIsa::kAvx2:
      return Avx2Kernels();
    case KernelIsa::kPortable:
      break;
  }
#else
  (void)isa;  // CpuHasIsa never allows another set here
#endif
  return PortableKernels();
}

const KernelSet& ActiveKernels() { return Effective().sets[static_cast<int>(ActiveIsa())]; }

void SetBlocking(int kc, int mc, int nc) {
  for (int i = 0; i < kKernelIsaCount; ++i) {
    const KernelSet& base = KernelsFor(static_cast<KernelIsa>(i));
    KernelSet& set = Effective().sets[i];
    set.kc = kc > 0 ? kc : base.kc;
    set.mc = mc > 0 ? std::max(base.mr, mc / base.mr * base.mr) : base.mc;
    set.nc = nc > 0 ? nc : base.nc;
  }
}

namespace {

// ---------------------------------------------------------------------------------------------
// Blocking. Loop nest (BLIS): jc over NC columns -> pc over KC of k -> pack B panel (KC x NC,
// shared by the team) -> ic over MC rows -> pack A block (MC x KC, per thread) -> jr over NR ->
// ir over MR -> micro-kernel. The KC x NR B micro-panel (64 KiB at KC = 512) streams from L2
// past the A rows of the tile. Measured on Zen 5 (best of 3, 1 thread, 13056-row forward / weight
// gradient, GFLOP/s), with A packed: KC 128: 134 / 158, KC 192: 163 / 180, KC 256: 174-204 /
// 180-189, KC 384 and 512 no better than 256; MC 168 / 336 / 504 within noise. Since the fused
// paths read A in place, KC 512 (a 512-wide layer in one k block: C read and written once, half
// the kernel epilogues) is ahead, alternating in one session: 13056-row GEMM 35.1-35.7 ms against
// 38.4-39.0 on 1 thread, the return ODE 1,017-1,035 ms against 1,031-1,051, DFC's step 1-2 %;
// 256-row products and FQL's step equal or better. The isolated 14x32 kernel runs at 220 GFLOP/s
// (95% of peak) with A and B in cache, so the rest is packing and C traffic. NC 2048 covers every
// layer width in one panel. Each set carries its own (gemm_avx512.cc, gemm_avx2.cc,
// gemm_portable.cc); the figures above are the AVX-512 set's.

struct Problem {
  Trans ta, tb;
  int m, n, k;
  float alpha;
  const float* a;
  int lda;
  const float* b;
  int ldb;
  float beta;
  float* c;
  int ldc;
  const float* bias;
};

// Per-thread packing buffers: allocated (64-byte aligned, pre-touched, huge pages when large) the
// first time a thread needs them, then reused; they only grow, so steady state never allocates.
struct ThreadBuffers {
  AlignedBuffer<float> a_pack;
  AlignedBuffer<float> b_pack;
  static float* Ensure(AlignedBuffer<float>& buffer, std::size_t size) {
    if (buffer.size() < size) buffer = AlignedBuffer<float>(size);
    return buffer.data();
  }
};
thread_local ThreadBuffers t_buffers;

// Packs rows [i0, i0 + rows) x k range [p0, p0 + kc) of op(A) into one MR x kc micro-panel.
template <int MR>
void PackAPanel(const Problem& pr, int i0, int rows, int p0, int kc, float* out) {
  if (pr.ta == Trans::kNo) {
    for (int r = 0; r < rows; ++r) {
      const float* src = pr.a + static_cast<std::ptrdiff_t>(i0 + r) * pr.lda + p0;
      for (int p = 0; p < kc; ++p) out[p * MR + r] = src[p];
    }
    for (int r = rows; r < MR; ++r) {
      for (int p = 0; p < kc; ++p) out[p * MR + r] = 0.0f;
    }
  } else {
    for (int p = 0; p < kc; ++p) {
      const float* src = pr.a + static_cast<std::ptrdiff_t>(p0 + p) * pr.lda + i0;
      float* dst = out + p * MR;
      for (int r = 0; r < rows; ++r) dst[r] = src[r];
      for (int r = rows; r < MR; ++r) dst[r] = 0.0f;
    }
  }
}

// Packs k range [p0, p0 + kc) x columns [j0, j0 + cols) of op(B) into one kc x NR micro-panel.
template <int NR>
void PackBPanel(const Problem& pr, int p0, int kc, int j0, int cols, float* out) {
  if (pr.tb == Trans::kNo) {
    for (int p = 0; p < kc; ++p) {
      const float* src = pr.b + static_cast<std::ptrdiff_t>(p0 + p) * pr.ldb + j0;
      float* dst = out + p * NR;
      for (int j = 0; j < cols; ++j) dst[j] = src[j];
      for (int j = cols; j < NR; ++j) dst[j] = 0.0f;
    }
  } else {
    for (int j = 0; j < cols; ++j) {
      const float* src = pr.b + static_cast<std::ptrdiff_t>(j0 + j) * pr.ldb + p0;
      for (int p = 0; p < kc; ++p) out[p * NR + j] = src[p];
    }
    for (int j = cols; j < NR; ++j) {
      for (int p = 0; p < kc; ++p) out[p * NR + j] = 0.0f;
    }
  }
}

// Packs rows [i0, i0 + mc) x k range [p0, p0 + kc) of op(A) into consecutive MR x kc
// micro-panels. For A^T (A stored k x m) each stored row p holds the block's mc values
// contiguously, so the loop runs p-outer and reads whole row segments: packing panel by panel
// instead read 56 bytes per 2 KiB row and cost 7% of the weight-gradient product.
template <int MR>
void PackABlock(const KernelSet& ks, const Problem& pr, int i0, int mc, int p0, int kc,
                float* out) {
  if (pr.ta == Trans::kYes) {
    const int full = mc / MR, rem = mc % MR;
    for (int p = 0; p < kc; ++p) {
      const float* src = pr.a + static_cast<std::ptrdiff_t>(p0 + p) * pr.lda + i0;
      float* dst = out + p * MR;
      for (int q = 0; q < full; ++q) {
        // memcpy of a constant size: vector moves (the loop form compiled to scalar ones).
        std::memcpy(dst + static_cast<std::size_t>(q) * MR * kc, src + q * MR, sizeof(float) * MR);
      }
      if (rem != 0) {
        float* d = dst + static_cast<std::size_t>(full) * MR * kc;
        for (int r = 0; r < rem; ++r) d[r] = src[full * MR + r];
        for (int r = rem; r < MR; ++r) d[r] = 0.0f;
      }
    }
  } else {
    for (int ir = 0; ir < mc; ir += MR) {
      const int rows = std::min(MR, mc - ir);
      float* o = out + static_cast<std::size_t>(ir) * kc;
      if (ks.pack_a_rows != nullptr) {
        ks.pack_a_rows(pr.a + static_cast<std::ptrdiff_t>(i0 + ir) * pr.lda + p0, pr.lda, rows, kc,
                       o);
      } else {
        PackAPanel<MR>(pr, i0 + ir, rows, p0, kc, o);
      }
    }
  }
  if (ks.a_copies > 1) {
    // Each value a_copies times, expanded in place from the end (a value's copies land at or
    // past it, on values already read).
    const std::size_t n = static_cast<std::size_t>((mc + MR - 1) / MR * MR) * kc;
    const int copies = ks.a_copies;
    for (std::size_t idx = n; idx-- > 0;) {
      const float v = out[idx];
      for (int c = copies - 1; c >= 0; --c) out[idx * copies + c] = v;
    }
  }
}

// Packs k range [p0, p0 + kc) of op(B), micro-panels [q_begin, q_end) of the column block that
// starts at jc and ends at j_end, into b_pack (panel q at q * kc * NR). B not transposed: p-outer
// over whole row segments, as for A above.
template <int NR>
void PackBBlock(const KernelSet& ks, const Problem& pr, int p0, int kc, int jc, int j_end,
                int q_begin, int q_end, float* b_pack) {
  if (pr.tb == Trans::kNo) {
    for (int p = 0; p < kc; ++p) {
      const float* src = pr.b + static_cast<std::ptrdiff_t>(p0 + p) * pr.ldb;
      for (int q = q_begin; q < q_end; ++q) {
        const int j0 = jc + q * NR;
        const int cols = std::min(NR, j_end - j0);
        float* d = b_pack + static_cast<std::size_t>(q) * kc * NR + p * NR;
        if (cols == NR) {
          std::memcpy(d, src + j0, sizeof(float) * NR);
        } else {
          for (int j = 0; j < cols; ++j) d[j] = src[j0 + j];
          for (int j = cols; j < NR; ++j) d[j] = 0.0f;
        }
      }
    }
    return;
  }
  for (int q = q_begin; q < q_end; ++q) {
    const int j0 = jc + q * NR;
    const int cols = std::min(NR, j_end - j0);
    float* o = b_pack + static_cast<std::size_t>(q) * kc * NR;
    if (ks.pack_b_cols != nullptr) {
      ks.pack_b_cols(pr.b + static_cast<std::ptrdiff_t>(j0) * pr.ldb + p0, pr.ldb, cols, kc, o);
    } else {
      PackBPanel<NR>(pr, p0, kc, j0, cols, o);
    }
  }
}

using PackABlockFn = void (*)(const KernelSet&, const Problem&, int, int, int, int, float*);
using PackBBlockFn = void (*)(const KernelSet&, const Problem&, int, int, int, int, int, int,
                              float*);

struct Packers {
  PackABlockFn pack_a;
  PackBBlockFn pack_b;
};

// The tile shapes of the three sets (gemm_avx512.cc 14 x 32, gemm_avx2.cc 6 x 16,
// gemm_portable.cc 5 x 8).
Packers PackersFor(const KernelSet& ks) {
  if (ks.mr == 14 && ks.nr == 32) return {&PackABlock<14>, &PackBBlock<32>};
  if (ks.mr == 6 && ks.nr == 16) return {&PackABlock<6>, &PackBBlock<16>};
  DFC_CHECK(ks.mr == 5 && ks.nr == 8) << "no packers for the " << ks.name << " tile";
  return {&PackABlock<5>, &PackBBlock<8>};
}

// Splits [0, units) into `parts` contiguous near-equal ranges; returns range `index`.
inline void SplitRange(int units, int parts, int index, int* begin, int* end) {
  *begin = static_cast<int>(static_cast<long>(units) * index / parts);
  *end = static_cast<int>(static_cast<long>(units) * (index + 1) / parts);
}

// k blocks of near-equal size <= ks.kc, a function of k alone (so of no thread count).
inline int KcFor(const KernelSet& ks, int k) {
  const int blocks = (k + ks.kc - 1) / ks.kc;
  return (k + blocks - 1) / blocks;
}

// The work of thread `tid` of a team of `nt` that shares one packed B panel: rows
// [row_begin, row_end) of C, columns [col_begin, col_end). b_shared holds two panels of
// b_panel_size floats (double buffered, so one barrier per panel suffices).
void PackedBody(const KernelSet& ks, const Packers& pk, const Problem& pr, int row_begin,
                int row_end, int col_begin, int col_end, int tid, int nt, float* b_shared,
                std::size_t b_panel_size) {
  const int mr = ks.mr, nr = ks.nr;
  const int kc_max = KcFor(ks, pr.k);
  const int mc_max = std::max(mr, ks.mc / mr * mr);
  // Sized for the largest kc any k can give (ks.kc), not this k's: KcFor is not monotonic in k
  // (k = 250 gives one block of 250, k = 300 two of 150), so a shape-sized buffer would regrow
  // when a smaller batch follows a larger one.
  float* a_pack = ThreadBuffers::Ensure(t_buffers.a_pack,
                                        static_cast<std::size_t>(mc_max) * ks.kc * ks.a_copies);
  int iteration = 0;
  for (int jc = col_begin; jc < col_end; jc += ks.nc) {
    const int nc = std::min(ks.nc, col_end - jc);
    const int b_panels = (nc + nr - 1) / nr;
    for (int pc = 0; pc < pr.k; pc += kc_max) {
      const int kc = std::min(kc_max, pr.k - pc);
      float* b_pack = b_shared + (iteration & 1) * b_panel_size;
      ++iteration;
      int q_begin, q_end;
      SplitRange(b_panels, nt, tid, &q_begin, &q_end);
      pk.pack_b(ks, pr, pc, kc, jc, jc + nc, q_begin, q_end, b_pack);
      if (nt > 1) {
#pragma omp barrier
      }
      const bool first = pc == 0;
      const float beta = first ? pr.beta : 1.0f;
      for (int ic = row_begin; ic < row_end; ic += mc_max) {
        const int mc = std::min(mc_max, row_end - ic);
        pk.pack_a(ks, pr, ic, mc, pc, kc, a_pack);
        for (int q = 0; q < b_panels; ++q) {
          const int j0 = jc + q * nr;
          const int cols = std::min(nr, jc + nc - j0);
          const float* bp = b_pack + static_cast<std::size_t>(q) * kc * nr;
          const float* bias = first && pr.bias != nullptr ? pr.bias + j0 : nullptr;
          for (int ir = 0; ir < mc; ir += mr) {
            ks.micro(kc, a_pack + static_cast<std::size_t>(ir) * kc * ks.a_copies, bp,
                     std::min(mr, mc - ir), cols, pr.alpha, beta, bias,
                     pr.c + static_cast<std::ptrdiff_t>(ic + ir) * pr.ldc + j0, pr.ldc);
          }
        }
      }
    }
  }
}

std::size_t BPanelSize(const KernelSet& ks, const Problem& pr, int cols) {
  const int nc = std::min(ks.nc, cols);
  return static_cast<std::size_t>(KcFor(ks, pr.k)) * ((nc + ks.nr - 1) / ks.nr * ks.nr);
}

// The largest BPanelSize any shape can ask for: what the B buffers are allocated at, so that
// steady state never regrows them whatever the sequence of shapes.
std::size_t MaxBPanelSize(const KernelSet& ks) {
  return static_cast<std::size_t>(ks.kc) * ((ks.nc + ks.nr - 1) / ks.nr * ks.nr);
}

void PackedGemm(const KernelSet& ks, const Problem& pr, int threads) {
  const Packers pk = PackersFor(ks);
  const int row_panels = (pr.m + ks.mr - 1) / ks.mr;
  if (threads <= 1) {
    const std::size_t size = BPanelSize(ks, pr, pr.n);
    float* b = ThreadBuffers::Ensure(t_buffers.b_pack, std::max(size, MaxBPanelSize(ks)));
    PackedBody(ks, pk, pr, 0, pr.m, 0, pr.n, 0, 1, b, 0);
    return;
  }
  const int col_panels = (pr.n + ks.nr - 1) / ks.nr;
  // Column split for short C (each thread packs all of A, its own B columns, no barriers): measured
  // here at 256 rows x 512 x 512 on 2 threads it gives 354-363 GFLOP/s against 287-333 for the row
  // split, which shares B panels but meets at a barrier per panel. It stays off for long k (a
  // 13056-deep weight gradient fell from 368 to 299 GFLOP/s with it: each thread would pack all of
  // a 26 MB A) and for C wide enough in rows to keep both threads busy between barriers.
  if (row_panels >= 24 * threads || col_panels < 2 * threads || pr.k > 2048) {
    // Row split: the team shares each packed B panel (packed cooperatively, one barrier per
    // panel) and every thread packs the A rows of its own share of C.
    const std::size_t size = BPanelSize(ks, pr, pr.n);
    float* b = ThreadBuffers::Ensure(t_buffers.b_pack, 2 * std::max(size, MaxBPanelSize(ks)));
#pragma omp parallel num_threads(threads)
    {
      const int nt = omp_get_num_threads(), tid = omp_get_thread_num();
      int p_begin, p_end;
      SplitRange(row_panels, nt, tid, &p_begin, &p_end);
      PackedBody(ks, pk, pr, std::min(pr.m, p_begin * ks.mr), std::min(pr.m, p_end * ks.mr), 0,
                 pr.n, tid, nt, b, size);
    }
  } else {
    // Column split for short C: each thread owns whole NR-column strips, packs its own B
    // columns and all of (the small) A.
#pragma omp parallel num_threads(threads)
    {
      const int nt = omp_get_num_threads(), tid = omp_get_thread_num();
      int q_begin, q_end;
      SplitRange(col_panels, nt, tid, &q_begin, &q_end);
      const int c0 = std::min(pr.n, q_begin * ks.nr), c1 = std::min(pr.n, q_end * ks.nr);
      const std::size_t size = BPanelSize(ks, pr, std::max(1, c1 - c0));
      float* b = ThreadBuffers::Ensure(t_buffers.b_pack, std::max(size, MaxBPanelSize(ks)));
      if (c1 > c0) PackedBody(ks, pk, pr, 0, pr.m, c0, c1, 0, 1, b, 0);
    }
  }
}

// Narrow C (n <= kSmallNMax): the dot form when op(A) rows are contiguous (op(B) transposed into
// an n x k buffer first if needed: n * k floats, negligible), the outer form for A^T. Rows are
// split among threads; every element is computed the same way whatever the split.
void SmallNGemm(const KernelSet& ks, const Problem& pr, int threads) {
  if (pr.ta == Trans::kNo) {
    const float* bt = pr.b;
    int ldbt = pr.ldb;
    if (pr.tb == Trans::kNo) {
      float* packed =
          ThreadBuffers::Ensure(t_buffers.b_pack, static_cast<std::size_t>(pr.n) * pr.k);
      for (int p = 0; p < pr.k; ++p) {
        const float* src = pr.b + static_cast<std::ptrdiff_t>(p) * pr.ldb;
        for (int j = 0; j < pr.n; ++j) packed[static_cast<std::size_t>(j) * pr.k + p] = src[j];
      }
      bt = packed;
      ldbt = pr.k;
    }
    auto rows = [&](int r0, int r1) {
      if (r1 <= r0) return;
      ks.small_n_dot(r1 - r0, pr.n, pr.k, pr.alpha, pr.a + static_cast<std::ptrdiff_t>(r0) * pr.lda,
                     pr.lda, bt, ldbt, pr.beta, pr.c + static_cast<std::ptrdiff_t>(r0) * pr.ldc,
                     pr.ldc, pr.bias);
    };
    constexpr int kUnit = 2;  // the dot kernel's row pair
    if (threads <= 1) {
      rows(0, pr.m);
      return;
    }
#pragma omp parallel num_threads(threads)
    {
      int u0, u1;
      SplitRange((pr.m + kUnit - 1) / kUnit, omp_get_num_threads(), omp_get_thread_num(), &u0, &u1);
      rows(std::min(pr.m, u0 * kUnit), std::min(pr.m, u1 * kUnit));
    }
    return;
  }
  const int b_row_stride = pr.tb == Trans::kNo ? pr.ldb : 1;
  const int b_col_stride = pr.tb == Trans::kNo ? 1 : pr.ldb;
  auto rows = [&](int r0, int r1) {
    if (r1 <= r0) return;
    ks.small_n_outer(r1 - r0, pr.n, pr.k, pr.alpha, pr.a + r0, pr.lda, pr.b, b_row_stride,
                     b_col_stride, pr.beta, pr.c + static_cast<std::ptrdiff_t>(r0) * pr.ldc, pr.ldc,
                     pr.bias);
  };
  constexpr int kUnit = 32;  // the outer kernel's row block
  if (threads <= 1) {
    rows(0, pr.m);
    return;
  }
#pragma omp parallel num_threads(threads)
  {
    int u0, u1;
    SplitRange((pr.m + kUnit - 1) / kUnit, omp_get_num_threads(), omp_get_thread_num(), &u0, &u1);
    rows(std::min(pr.m, u0 * kUnit), std::min(pr.m, u1 * kUnit));
  }
}

// C = beta * C + bias when k == 0 (no products to add).
void ScaleOnly(const Problem& pr) {
  for (int i = 0; i < pr.m; ++i) {
    float* ci = pr.c + static_cast<std::ptrdiff_t>(i) * pr.ldc;
    for (int j = 0; j < pr.n; ++j) {
      float v = pr.beta != 0.0f ? pr.beta * ci[j] : 0.0f;
      if (pr.bias != nullptr) v += pr.bias[j];
      ci[j] = v;
    }
  }
}

}  // namespace
}  // namespace gemm_internal

void Sgemm(Trans ta, Trans tb, int m, int n, int k, float alpha, const float* a, int lda,
           const float* b, int ldb, float beta, float* c, int ldc, const float* bias) {
  using namespace gemm_internal;
  if (m <= 0 || n <= 0) return;
  const Problem pr{ta, tb, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc, bias};
  if (k <= 0) {
    ScaleOnly(pr);
    return;
  }
  const KernelSet& ks = ActiveKernels();
  int threads = omp_in_parallel() ? 1 : omp_get_max_threads();
  // Below ~1 MFLOP the fork/join (a few microseconds) costs more than a second core gains.
  if (2.0 * m * n * k < 1.0e6) threads = 1;
  if (m <= 4 && tb == Trans::kNo) {
    const int a_row_stride = ta == Trans::kNo ? lda : 1;
    const int a_col_stride = ta == Trans::kNo ? 1 : lda;
    ks.small_m(m, n, k, alpha, a, a_row_stride, a_col_stride, b, ldb, beta, c, ldc, bias);
    return;
  }
  const bool has_small_n =
      ta == Trans::kNo ? ks.small_n_dot != nullptr : ks.small_n_outer != nullptr;
  if (n <= kSmallNMax && has_small_n) {
    SmallNGemm(ks, pr, threads);
    return;
  }
  PackedGemm(ks, pr, threads);
}

namespace {

// Narrow B (n <= kSmallNMax) is "packed" as its transpose, n x k, which the dot kernel reads.
bool PackedIsSmallN(const gemm_internal::KernelSet& ks, int n) {
  return n <= gemm_internal::kSmallNMax && ks.small_n_dot != nullptr;
}

}  // namespace

std::size_t SgemmPackedBSize(int k, int n) {
  using namespace gemm_internal;
  const KernelSet& ks = ActiveKernels();
  // Rounded up to whole cache lines, so that packed forms laid end to end stay 64-byte aligned.
  const std::size_t floats = PackedIsSmallN(ks, n)
                                 ? static_cast<std::size_t>(n) * k
                                 : static_cast<std::size_t>(k) * ((n + ks.nr - 1) / ks.nr * ks.nr);
  return (floats + 15) / 16 * 16;
}

void SgemmPackB(Trans tb, int k, int n, const float* b, int ldb, float* packed, int part,
                int parts) {
  using namespace gemm_internal;
  const KernelSet& ks = ActiveKernels();
  if (k <= 0 || n <= 0) return;
  if (PackedIsSmallN(ks, n)) {
    if (part != 0) return;  // n * k floats: one share
    for (int j = 0; j < n; ++j) {
      for (int p = 0; p < k; ++p) {
        packed[static_cast<std::size_t>(j) * k + p] =
            tb == Trans::kNo ? b[static_cast<std::ptrdiff_t>(p) * ldb + j]
                             : b[static_cast<std::ptrdiff_t>(j) * ldb + p];
      }
    }
    return;
  }
  const Problem pr{Trans::kNo, tb, 0, n, k, 1.0f, nullptr, 0, b, ldb, 0.0f, nullptr, 0, nullptr};
  const Packers pk = PackersFor(ks);
  const int panels = (n + ks.nr - 1) / ks.nr;
  const int kc_max = KcFor(ks, k);
  int q_begin, q_end;
  SplitRange(panels, parts, part, &q_begin, &q_end);
  // Block pc (k rows [pc, pc + kc)) at pc * panels * nr; panel q of it at q * kc * nr, as
  // PackedBody's shared panel holds it.
  for (int pc = 0; pc < k; pc += kc_max) {
    const int kc = std::min(kc_max, k - pc);
    pk.pack_b(ks, pr, pc, kc, 0, n, q_begin, q_end,
              packed + static_cast<std::size_t>(pc) * panels * ks.nr);
  }
}

void SgemmPackedSerial(int m, int n, int k, const float* a, int lda, const float* packed,
                       float beta, float* c, int ldc, const float* bias) {
  using namespace gemm_internal;
  if (m <= 0 || n <= 0) return;
  const Problem pr{Trans::kNo, Trans::kNo, m, n, k, 1.0f, a, lda, nullptr, 0, beta, c, ldc, bias};
  if (k <= 0) {
    ScaleOnly(pr);
    return;
  }
  const KernelSet& ks = ActiveKernels();
  if (PackedIsSmallN(ks, n)) {
    ks.small_n_dot(m, n, k, 1.0f, a, lda, packed, k, beta, c, ldc, bias);
    return;
  }
  const Packers pk = PackersFor(ks);
  const int mr = ks.mr, nr = ks.nr;
  const int panels = (n + nr - 1) / nr;
  const int kc_max = KcFor(ks, k);
  const int mc_max = std::max(mr, ks.mc / mr * mr);
  float* a_pack = ThreadBuffers::Ensure(t_buffers.a_pack,
                                        static_cast<std::size_t>(mc_max) * ks.kc * ks.a_copies);
  // Same per-element order as PackedBody: k blocks in sequence, bias and beta with the first.
  for (int ic = 0; ic < m; ic += mc_max) {
    const int mc = std::min(mc_max, m - ic);
    for (int pc = 0; pc < k; pc += kc_max) {
      const int kc = std::min(kc_max, k - pc);
      const bool first = pc == 0;
      const float beta_k = first ? beta : 1.0f;
      // A read in place where the kernels can (the fused paths' row blocks are in L2 already):
      // the packing pass cost ~2% of a DFC step on one thread; same bits either way.
      const bool direct = ks.micro_direct != nullptr;
      if (!direct) pk.pack_a(ks, pr, ic, mc, pc, kc, a_pack);
      const float* block = packed + static_cast<std::size_t>(pc) * panels * nr;
      for (int q = 0; q < panels; ++q) {
        const int j0 = q * nr;
        const int cols = std::min(nr, n - j0);
        const float* bp = block + static_cast<std::size_t>(q) * kc * nr;
        const float* bias_q = first && bias != nullptr ? bias + j0 : nullptr;
        for (int ir = 0; ir < mc; ir += mr) {
          float* ct = c + static_cast<std::ptrdiff_t>(ic + ir) * ldc + j0;
          if (direct) {
            ks.micro_direct(kc, a + static_cast<std::ptrdiff_t>(ic + ir) * lda + pc, lda, bp,
                            std::min(mr, mc - ir), cols, 1.0f, beta_k, bias_q, ct, ldc);
          } else {
            ks.micro(kc, a_pack + static_cast<std::size_t>(ir) * kc * ks.a_copies, bp,
                     std::min(mr, mc - ir), cols, 1.0f, beta_k, bias_q, ct, ldc);
          }
        }
      }
    }
  }
}

void SgemmScalePackedRows(int k, int n, const float* scale, float* packed) {
  using namespace gemm_internal;
  const KernelSet& ks = ActiveKernels();
  if (k <= 0 || n <= 0) return;
  if (PackedIsSmallN(ks, n)) {
    for (int j = 0; j < n; ++j) {
      float* col = packed + static_cast<std::size_t>(j) * k;
      for (int p = 0; p < k; ++p) col[p] *= scale[p];
    }
    return;
  }
  const int nr = ks.nr, panels = (n + nr - 1) / nr, kc_max = KcFor(ks, k);
  for (int pc = 0; pc < k; pc += kc_max) {
    const int kc = std::min(kc_max, k - pc);
    float* block = packed + static_cast<std::size_t>(pc) * panels * nr;
    for (int q = 0; q < panels; ++q) {
      float* panel = block + static_cast<std::size_t>(q) * kc * nr;
      for (int p = 0; p < kc; ++p) {
        const float sp = scale[pc + p];
        for (int j = 0; j < nr; ++j) panel[p * nr + j] *= sp;
      }
    }
  }
}

void SgemmReserveSerial() {
  using namespace gemm_internal;
  const KernelSet& ks = ActiveKernels();
  const int mc_max = std::max(ks.mr, ks.mc / ks.mr * ks.mr);
  ThreadBuffers::Ensure(t_buffers.a_pack, static_cast<std::size_t>(mc_max) * ks.kc * ks.a_copies);
}

int SgemmRowUnit() { return gemm_internal::ActiveKernels().mr; }

int SgemmBlockPanels() { return gemm_internal::ActiveKernels().fused_panels; }

std::string SgemmKernelName() { return gemm_internal::ActiveKernels().name; }

}  // namespace dfc::nn
