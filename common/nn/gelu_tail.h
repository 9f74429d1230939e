// GeluTailRows: the element-wise pass of Mlp::IntegrateEuler's fused path over one row block (see
// mlp.h). For each of n rows and each of `width` columns it forms the layer's pre-activation z
// (one of three forms below), writes g = gelu(z) (FQL's tanh GELU, gelu.h), and optionally
// gathers per-row statistics of g: LayerNorm's mean and rstd, and a dot product with a vector.
//
// Why statistics instead of normalising: LayerNorm's affine map is folded into the next layer
// (z' = rstd (g W~ - mean c1) + c2 with W~ = diag(gamma) W, c1 = gamma W, c2 = beta W + b), so the
// normalised row is never written; the pre-activation form `kFolded` applies that map as it reads
// the next GEMM's output. The variance is E[g^2] - E[g]^2 (clamped at 0), as Flax's LayerNorm
// computes it.
//
// Pre-activation forms, z(i, j):
//   kFirst:  base(i, j) + sum_d x(i, d) wx(d, j) + t wt(j)   (the first layer: conditioning share
//            `base` computed once, x and t per step)
//   kPlain:  acc(i, j)                                        (bias already added by the GEMM)
//   kFolded: rstd_prev(i) (acc(i, j) - mean_prev(i) c1(j)) + c2(j)
// acc / base rows have stride ld; g (rows of stride width) may be the same memory as acc.
// Outputs: mean / rstd (n each) when not null (LayerNorm, epsilon 1e-6); dot(i) = sum_j g(i, j)
// w_dot(j) when w_dot is not null. Every pass here runs the active kernel set's code (isa.h;
// gelu_tail_simd.h, one source for avx512, avx2 and portable). Stateless and thread-safe on
// disjoint rows.
#pragma once

#include <cstdint>

#include "common/nn/isa.h"

namespace dfc::nn {

enum class PreActivation { kFirst, kPlain, kFolded };

struct GeluTailIn {
  PreActivation form = PreActivation::kPlain;
  const float* acc = nullptr;  // kPlain / kFolded: the GEMM output; kFirst: base
  int ld = 0;
  // kFirst
  const float* x = nullptr;  // n x x_dim
  int x_dim = 0;
  const float* wx = nullptr;  // x_dim x width
  const float* wt = nullptr;  // width
  float t = 0;
  // kFolded
  const float* mean_prev = nullptr;  // n
  const float* rstd_prev = nullptr;  // n
  const float* c1 = nullptr;         // width
  const float* c2 = nullptr;         // width
};

// g16 (bf16 bits, gemm_bf16.h's Bf16): when not null, g rounded to bf16 is written there (rows
// of stride ld16, even and >= width; the columns from width on are set to 0) for the next layer's
// bf16 GEMM, instead of float g (g may be null), and the statistics and the dot product are taken
// from the rounded values, so that the folded layer is exactly LayerNorm of what the GEMM reads.
struct GeluTailOut {
  float* g = nullptr;  // n x width
  std::uint16_t* g16 = nullptr;
  int ld16 = 0;
  float* mean = nullptr;
  float* rstd = nullptr;
  const float* w_dot = nullptr;  // width
  float* dot = nullptr;          // n
};

void GeluTailRows(int n, int width, const GeluTailIn& in, const GeluTailOut& out);

// GeluLayerNormRows: the element-wise pass of a hidden layer in every other float forward path of
// Mlp (training Forward, Infer, fused or layered: one function, so they agree bitwise). For each
// of n rows of `width` values at z (row stride width): h = gelu(z), then, when gamma is not null,
// LayerNorm of h in place (epsilon 1e-6; the variance as E[h^2] - E[h]^2, clamped at 0, gathered
// in the GELU pass, as Flax computes it; one pass fewer over the row than layer_norm.h's two-pass
// form, which the double path keeps). Training caches, each when not null: dgelu = gelu'(z) (may be
// z itself: each vector of z is read before its derivative is stored), xhat (n x width) and rstd
// (n). h may be z when dgelu is null. GELU in the division form of gelu_tail_simd.h. Stateless
// and thread-safe on disjoint rows. h16 (inference only, bf16 bits): when not null, the layer's
// output (LayerNorm's, or GELU's without it) rounded to bf16 is also written there, rows of stride
// ld16 (even, >= width; columns from width on set to 0), for the next layer's bf16 GEMM; with
// LayerNorm, h then holds GELU's output only.
struct GeluLayerNormOut {
  float* h = nullptr;
  std::uint16_t* h16 = nullptr;
  int ld16 = 0;
  float* dgelu = nullptr;
  const float* gamma = nullptr;  // LayerNorm scale; null: no LayerNorm
  const float* beta = nullptr;
  float* xhat = nullptr;
  float* rstd = nullptr;
};

void GeluLayerNormRows(int n, int width, const float* z, const GeluLayerNormOut& out);

// GeluLayerNormBackwardRows: the backward of GeluLayerNormRows's training form over n rows (row
// stride width), in place: g holds dL/dh on entry (h the LayerNorm output, or GELU's without
// LayerNorm) and dL/dz on exit, from the forward's caches (layer_norm.h's formulas: dx = rstd (dy
// gamma - mean(dy gamma) - xhat mean(dy gamma xhat)), then times gelu'(z)). When db is not null,
// each row's dL/dz is added into db and, with LayerNorm, dy xhat into dgamma and dy into dbeta.
// Two passes over each row where the row kernels make seven. Thread-safe on disjoint rows and
// accumulators.
struct GeluLayerNormGrad {
  const float* dgelu = nullptr;  // n x width
  const float* gamma = nullptr;  // null: no LayerNorm
  const float* xhat = nullptr;   // n x width (LayerNorm)
  const float* rstd = nullptr;   // n (LayerNorm)
  float* db = nullptr;           // width each, accumulated; null: no parameter gradients
  float* dgamma = nullptr;
  float* dbeta = nullptr;
};

void GeluLayerNormBackwardRows(int n, int width, float* g, const GeluLayerNormGrad& in);

// StrassenTailRows: GeluTailRows for IntegrateEuler's Strassen path (strassen.h), over a block of
// n rows cut into halves of h = (n + 1) / 2: row i pairs with row i + h (absent for i + h >= n,
// when n is odd). The layer's width w is split in halves w2 = w / 2 (a multiple of 16).
//   Input, kFirst: as GeluTailRows (base rows of stride ld, x, wx, wt, t). kFolded: the seven
//   products M1..M7 of the layer (m[q], h x w2 each, row stride w2), from which the pass forms
//   C11 = M1 + M4 - M5 + M7, C12 = M3 + M5, C21 = M2 + M4, C22 = M1 - M2 + M3 + M6 (C11 | C12 are
//   rows i < h, C21 | C22 rows i + h) and then z = rstd_prev (C - mean_prev c1) + c2.
//   Output: g = gelu(z) not as rows but as the next layer's seven A operands (operands[o], h x w2
//   each, order StrassenOperand of strassen.h; an absent bottom row counts as zeros), or nothing
//   when operands[0] is null (the last hidden layer, which feeds only the output dot); mean /
//   rstd / dot of every row (n) as GeluTailRows. The same GELU operations as GeluTailRows, four
//   vectors at a time. w2 must be a multiple of 16 (every set's vector lanes divide it).
//   StrassenTailAvailable() says whether the active set uses the Strassen ODE at all (where it
//   was measured to pay).
// Stateless and thread-safe on disjoint blocks.
struct StrassenTailIn {
  GeluTailIn rows;         // form (kFirst or kFolded), kFirst's inputs, kFolded's stats
  const float* m[7] = {};  // kFolded: the products
};
struct StrassenTailOut {
  float* operands[7] = {};  // the next layer's A operands; all null: none
  float* mean = nullptr;    // n
  float* rstd = nullptr;    // n
  const float* w_dot = nullptr;
  float* dot = nullptr;  // n
};
bool StrassenTailAvailable();
void StrassenTailRows(int n, int width, const StrassenTailIn& in, const StrassenTailOut& out);

namespace gelu_tail_internal {
using RowsFn = void (*)(int n, int width, const GeluTailIn& in, const GeluTailOut& out);
using LayerRowsFn = void (*)(int n, int width, const float* z, const GeluLayerNormOut& out);
using LayerBackRowsFn = void (*)(int n, int width, float* g, const GeluLayerNormGrad& in);
using StrassenRowsFn = void (*)(int n, int width, const StrassenTailIn& in,
                                const StrassenTailOut& out);
// One kernel set's passes (gelu_tail_simd.h instantiated in gelu_tail_avx512.cc,
// gelu_tail_avx2.cc, gelu_tail_portable.cc). Call a set's only where CpuHasIsa says so.
struct TailKernels {
  RowsFn rows;
  LayerRowsFn layer_rows;
  LayerBackRowsFn layer_back_rows;
  StrassenRowsFn strassen_rows;
  bool strassen_pays;  // whether IntegrateEuler takes the Strassen path on this set (measured)
};
const TailKernels& Avx512Tail();
const TailKernels& Avx2Tail();
const TailKernels& PortableTail();
const TailKernels& TailKernelsFor(KernelIsa isa);
}  // namespace gelu_tail_internal

}  // namespace dfc::nn
