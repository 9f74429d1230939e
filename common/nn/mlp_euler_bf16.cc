// Mlp::IntegrateEuler on a kBf16Inference workspace (mlp.h, matmul_precision.h): the classic fused
// path of mlp_euler.cc with every product whose input is a hidden activation on the bf16 GEMM
// (gemm_bf16.h: bf16 inputs, float32 products and accumulation):
//   - the kernels of layers 1.. (and of the output layer where it is a GEMM) packed to bf16 once
//     per call, diag(gamma) W after a LayerNorm (Bf16PackB's row_scale), and the fold's c1 taken
//     from the packed kernel's column sums (Bf16PackedColumnSums), so that the fold subtracts
//     exactly mean * (what the GEMM adds for a constant row);
//   - each element-wise pass writes its g rounded to bf16 (GeluTailOut::g16) as the next GEMM's
//     input and takes LayerNorm's statistics from the rounded values: the folded layer is then
//     exactly LayerNorm of what the GEMM reads, times bf16(gamma W);
//   - the first layer's conditioning share and its x and t terms stay float (they read the
//     caller's input), and so does a scalar output's dot product (float g, float gamma w).
// Blocks are whole bf16 micro-tiles (Bf16RowUnit()); every row's arithmetic is independent of the
// block it falls in, so results are bitwise identical for any thread count.
#include <cstddef>

#include "common/check.h"
#include "common/nn/fused_blocks.h"
#include "common/nn/gelu_tail.h"
#include "common/nn/mlp.h"

namespace dfc::nn {
namespace {
// A bf16 activation row's stride: the GEMM reads A in pairs, so odd widths get a zero column.
int Bf16Stride(int width) { return (width + 1) / 2 * 2; }
}  // namespace

template <typename T>
void Mlp<T>::IntegrateEulerBf16(const float* input, float* x, int rows, int steps,
                                InferenceWorkspace<T>& ws) const {
  if constexpr (std::is_same_v<T, float>) {
    const int x_dim = spec_.output_dim, width_in = spec_.input_dim;
    const int cond_dim = width_in - x_dim - 1;
    const int layers = static_cast<int>(hidden_.size());
    const bool ln = spec_.layer_norm;
    const bool output_dot = ln && x_dim == 1;
    const float dt = 1.0f / static_cast<float>(steps);
    DFC_CHECK(ws.packed16_offset_.size() == hidden_.size()) << "workspace made for another network";
    // The bf16 forms of every GEMM after the first layer, and c1 from them.
    for (int l = 1; l <= layers; ++l) {
      if (l == layers && output_dot) break;  // the output is a float dot product
      const Linear<float>& lin = l < layers ? hidden_[l].linear : output_;
      Bf16* packed = ws.packed16_.data() + ws.packed16_offset_[l - 1];
      const float* gamma = ln ? params_.value(hidden_[l - 1].gamma) : nullptr;
      Bf16PackB(Trans::kNo, lin.in, lin.out, params_.value(lin.w), lin.out, gamma, packed);
      if (ln)
        Bf16PackedColumnSums(lin.in, lin.out, packed, ws.fold_.data() + ws.fold_offset_[l - 1]);
    }
    const Linear<float>& first = hidden_[0].linear;
    const int width0 = first.out;
    const float* w_x = params_.value(first.w) + static_cast<std::size_t>(cond_dim) * width0;
    const float* w_t = w_x + static_cast<std::size_t>(x_dim) * width0;
    const float* w_dot = ws.fold_.data() + ws.fold_offset_[layers];
    const int unit = Bf16RowUnit();
    const std::size_t block_rows = static_cast<std::size_t>(FusedPanels()) * unit;
    const std::size_t block_floats = block_rows * spec_.max_width();
    const std::size_t block_bf16 = block_rows * Bf16Stride(spec_.max_width());
    ForEachFusedBlock(
        rows, 2.0 * rows * MacsPerRow() * steps,
        [&] {
          FusedBlockBuffers& buf = ThreadFusedBuffers();
          FusedBlockBuffers::Grow(buf.a, block_floats);
          FusedBlockBuffers::Grow(buf.a16, block_bf16);
          FusedBlockBuffers::Grow(buf.base, block_rows * width0);
          FusedBlockBuffers::Grow(buf.velocity, block_rows * x_dim);
          FusedBlockBuffers::Grow(buf.stats, 5 * block_rows);
          SgemmReserveSerial();
        },
        [&](int r0, int n) {
          FusedBlockBuffers& buf = ThreadFusedBuffers();
          float* base = buf.base.data();
          SgemmPackedSerial(n, width0, cond_dim, input + static_cast<std::size_t>(r0) * width_in,
                            width_in, ws.packed_.data() + ws.packed_offset_[0], 0.0f, base, width0,
                            params_.value(first.b));
          float* xb = x + static_cast<std::size_t>(r0) * x_dim;
          float* v = buf.velocity.data();
          float* acc = buf.a.data();  // each GEMM's float output; the last layer's g for a dot
          Bf16* g16 = buf.a16.data();
          EulerStats stats = EulerStatsOf(buf, block_rows);
          float** mean = stats.mean;
          float** rstd = stats.rstd;
          float* dot = stats.dot;
          for (int k = 0; k < steps; ++k) {
            for (int l = 0; l < layers; ++l) {
              const Linear<float>& lin = hidden_[l].linear;
              const int width = lin.out;
              const int cur = l & 1, prev = cur ^ 1;
              GeluTailIn in;
              if (l == 0) {
                in.form = PreActivation::kFirst;
                in.acc = base;
                in.ld = width0;
                in.x = xb;
                in.x_dim = x_dim;
                in.wx = w_x;
                in.wt = w_t;
                in.t = static_cast<float>(k) * dt;
              } else {
                const int ld_in = Bf16Stride(lin.in);
                Bf16GemmPackedSerial(n, width, ld_in, g16, ld_in,
                                     ws.packed16_.data() + ws.packed16_offset_[l - 1], 0.0f, acc,
                                     width, ln ? nullptr : params_.value(lin.b));
                in.form = ln ? PreActivation::kFolded : PreActivation::kPlain;
                in.acc = acc;
                in.ld = width;
                if (ln) {
                  in.mean_prev = mean[prev];
                  in.rstd_prev = rstd[prev];
                  in.c1 = ws.fold_.data() + ws.fold_offset_[l - 1];
                  in.c2 = in.c1 + width;
                }
              }
              GeluTailOut out;
              if (output_dot && l == layers - 1) {
                out.g = acc;  // feeds only the float dot: kept float, in place
                out.w_dot = w_dot;
                out.dot = dot;
              } else {
                out.g16 = g16;  // the GEMM above has read all of it: overwritten in place
                out.ld16 = Bf16Stride(width);
              }
              if (ln) {
                out.mean = mean[cur];
                out.rstd = rstd[cur];
              }
              GeluTailRows(n, width, in, out);
            }
            const int last = (layers - 1) & 1;
            if (output_dot) {
              FoldScalarOutput(n, mean[last], rstd[last], dot,
                               ws.fold_.data() + ws.fold_offset_[layers - 1], v);
            } else {
              const int ld_in = Bf16Stride(output_.in);
              Bf16GemmPackedSerial(n, x_dim, ld_in, g16, ld_in,
                                   ws.packed16_.data() + ws.packed16_offset_[layers - 1], 0.0f, v,
                                   x_dim, ln ? nullptr : params_.value(output_.b));
              if (ln) {
                FoldOutputRows(n, x_dim, mean[last], rstd[last],
                               ws.fold_.data() + ws.fold_offset_[layers - 1], v);
              }
            }
            for (long i = 0; i < static_cast<long>(n) * x_dim; ++i) xb[i] += dt * v[i];
          }
        },
        /*thread_independent=*/false, unit);
  } else {
    (void)input;
    (void)x;
    (void)rows;
    (void)steps;
    (void)ws;
  }
}

template void Mlp<float>::IntegrateEulerBf16(const float*, float*, int, int,
                                             InferenceWorkspace<float>&) const;
template void Mlp<double>::IntegrateEulerBf16(const float*, float*, int, int,
                                              InferenceWorkspace<double>&) const;

}  // namespace dfc::nn
