// Mlp::IntegrateEuler's Strassen path (mlp.h, strassen.h): the fused path of mlp_euler.cc, row
// blocks through all K steps while they stay in L2, with each hidden layer l >= 1 as Strassen's
// seven half-size products. A block of n rows is two halves of h = (n + 1) / 2 (rows i and i + h
// pair up); it never exists as rows between layers, only as the next layer's seven A operands
// (h x w/2 each), which the element-wise pass (StrassenTailRows) writes straight from the
// previous layer's seven products, forming C, LayerNorm's fold, GELU and the row statistics on
// the way. The last hidden layer's pass writes no operands, only the output dot.
//
// Per step and block the products are 7/8 of the classical multiply-adds; the price is the
// pass's extra loads and stores (7 products read, 7 operands written, instead of 1 and 1), all
// in L2. Blocks are cut independently of the thread count (a row's result depends on its
// partner row), so the bits are the same on any number of threads.
#include <cstddef>

#include "common/check.h"
#include "common/nn/fused_blocks.h"
#include "common/nn/gelu_tail.h"
#include "common/nn/mlp.h"
#include "common/nn/strassen.h"

namespace dfc::nn {

template <typename T>
void Mlp<T>::IntegrateEulerStrassen(const float* input, float* x, int rows, int steps,
                                    InferenceWorkspace<T>& ws) const {
  if constexpr (!std::is_same_v<T, float>) {
    DFC_CHECK(false) << "the Strassen path is float only";
  } else {
    const int layers = static_cast<int>(hidden_.size());
    const Linear<float>& first = hidden_[0].linear;
    const int w = first.out, w2 = w / 2;
    const int width_in = spec_.input_dim, cond_dim = width_in - 2;  // x_dim 1
    const std::size_t per_layer = StrassenPackedBSize(w, w), form = StrassenFormSize(w, w);
    for (int l = 1; l < layers; ++l) {
      StrassenPackB(w, w, params_.value(hidden_[l].linear.w), w,
                    params_.value(hidden_[l - 1].gamma),
                    ws.strassen_forms_.data() + (l - 1) * per_layer, ws.strassen_scratch_.data());
    }
    const float* w_x = params_.value(first.w) + static_cast<std::size_t>(cond_dim) * w;
    const float* w_t = w_x + w;
    const float* w_dot = ws.fold_.data() + ws.fold_offset_[layers];
    const float* out_fold = ws.fold_.data() + ws.fold_offset_[layers - 1];  // c1, c2 of the output
    const float dt = 1.0f / static_cast<float>(steps);
    const std::size_t block_rows = static_cast<std::size_t>(FusedPanels()) * SgemmRowUnit();
    const std::size_t quarter = (block_rows + 1) / 2 * static_cast<std::size_t>(w2);
    ForEachFusedBlock(
        rows, 2.0 * rows * MacsPerRow() * steps,
        [&] {
          FusedBlockBuffers& buf = ThreadFusedBuffers();
          FusedBlockBuffers::Grow(buf.base, block_rows * w);
          FusedBlockBuffers::Grow(buf.stats, 5 * block_rows);
          FusedBlockBuffers::Grow(buf.strassen, 14 * quarter);
          SgemmReserveSerial();
        },
        [&](int r0, int n) {
          FusedBlockBuffers& buf = ThreadFusedBuffers();
          float* base = buf.base.data();
          SgemmPackedSerial(n, w, cond_dim, input + static_cast<std::size_t>(r0) * width_in,
                            width_in, ws.packed_.data() + ws.packed_offset_[0], 0.0f, base, w,
                            params_.value(first.b));
          const int h = (n + 1) / 2;
          float* operand[7];
          float* product[7];
          for (int q = 0; q < 7; ++q) {
            operand[q] = buf.strassen.data() + q * quarter;
            product[q] = buf.strassen.data() + (7 + q) * quarter;
          }
          float* xb = x + r0;
          EulerStats stats = EulerStatsOf(buf, block_rows);
          float** mean = stats.mean;
          float** rstd = stats.rstd;
          float* dot = stats.dot;
          for (int k = 0; k < steps; ++k) {
            for (int l = 0; l < layers; ++l) {
              const int cur = l & 1, prev = cur ^ 1;
              StrassenTailIn in;
              GeluTailIn& r = in.rows;
              if (l == 0) {
                r.form = PreActivation::kFirst;
                r.acc = base;
                r.ld = w;
                r.x = xb;
                r.x_dim = 1;
                r.wx = w_x;
                r.wt = w_t;
                r.t = static_cast<float>(k) * dt;
              } else {
                const float* forms = ws.strassen_forms_.data() + (l - 1) * per_layer;
                for (int q = 0; q < 7; ++q) {
                  SgemmPackedSerial(h, w2, w2, operand[kStrassenOperandOf[q]], w2, forms + q * form,
                                    0.0f, product[q], w2);
                  in.m[q] = product[q];
                }
                r.form = PreActivation::kFolded;
                r.mean_prev = mean[prev];
                r.rstd_prev = rstd[prev];
                r.c1 = ws.fold_.data() + ws.fold_offset_[l - 1];
                r.c2 = r.c1 + w;
              }
              StrassenTailOut out;
              out.mean = mean[cur];
              out.rstd = rstd[cur];
              if (l < layers - 1) {
                for (int q = 0; q < 7; ++q) out.operands[q] = operand[q];
              } else {
                out.w_dot = w_dot;
                out.dot = dot;
              }
              StrassenTailRows(n, w, in, out);
            }
            const int last = (layers - 1) & 1;
            for (int i = 0; i < n; ++i) {
              const float v = rstd[last][i] * (dot[i] - mean[last][i] * out_fold[0]) + out_fold[1];
              xb[i] += dt * v;
            }
          }
        },
        /*thread_independent=*/true);
  }
}

template void Mlp<float>::IntegrateEulerStrassen(const float*, float*, int, int,
                                                 InferenceWorkspace<float>&) const;
template void Mlp<double>::IntegrateEulerStrassen(const float*, float*, int, int,
                                                  InferenceWorkspace<double>&) const;

}  // namespace dfc::nn
