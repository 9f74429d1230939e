// Mlp::IntegrateEuler (mlp.h): the K-step Euler sampler of a flow-matching vector field, the
// largest cost of a DFC step (the target critic's ODE over B x M rows is three quarters of its
// FLOPs). The float path takes each row block through all K steps while it stays in L2:
//   - the first layer's conditioning share, c W_c + b, once per block (the rows change only in x
//     and t between steps);
//   - every hidden layer's GEMM on the block with its kernel packed once per call, then one
//     element-wise pass (GeluTailRows) that forms the pre-activation, applies GELU and gathers
//     LayerNorm's row statistics;
//   - LayerNorm folded into the next layer instead of applied: with g the GELU output,
//       LN(g) W + b = rstd (g W~ - mean c1) + c2,  W~ = diag(gamma) W, c1 = gamma W, c2 = beta W +
//       b,
//     so the next GEMM reads g itself and the next pass applies rstd, mean, c1, c2 as it reads the
//     GEMM's output; a scalar output layer becomes a dot product inside the last pass.
// That leaves one pass over each activation instead of GELU's and LayerNorm's three. The
// variance is E[g^2] - E[g]^2, as Flax's LayerNorm computes it, so the result agrees with
// step-by-step Infer to float rounding, not bitwise (tested). A kBf16Inference workspace runs
// the hidden layers' and the output layer's products on the bf16 GEMM (mlp_euler_bf16.cc).
#include <cstddef>
#include <utility>

#include "common/check.h"
#include "common/nn/fused_blocks.h"
#include "common/nn/gelu_tail.h"
#include "common/nn/mlp.h"

namespace dfc::nn {

template <typename T>
void Mlp<T>::IntegrateEuler(T* input, T* x, int rows, int steps, T* velocity,
                            InferenceWorkspace<T>& ws) const {
  const int x_dim = spec_.output_dim, width_in = spec_.input_dim;
  const int cond_dim = width_in - x_dim - 1;
  DFC_CHECK(cond_dim >= 0) << "IntegrateEuler needs input [cond | x | t] and output x: "
                           << spec_.DebugString();
  DFC_CHECK(rows > 0 && rows <= ws.max_rows_)
      << "IntegrateEuler of " << rows << " rows on a workspace sized for " << ws.max_rows_;
  const T dt = T(1) / static_cast<T>(steps);
  if constexpr (!std::is_same_v<T, float>) {
    // double (the reference): step by step through Infer, x and t written into the input rows.
    for (int k = 0; k < steps; ++k) {
      const T t = static_cast<T>(k) * dt;
      for (int r = 0; r < rows; ++r) {
        T* row = input + static_cast<long>(r) * width_in + cond_dim;
        for (int d = 0; d < x_dim; ++d) row[d] = x[static_cast<long>(r) * x_dim + d];
        row[x_dim] = t;
      }
      Infer(input, rows, velocity, ws);
      for (long i = 0; i < static_cast<long>(rows) * x_dim; ++i) x[i] += dt * velocity[i];
    }
  } else {
    (void)velocity;  // the fused path keeps its field values per block
    DFC_CHECK(!hidden_.empty()) << "IntegrateEuler needs a hidden layer";
    const int layers = static_cast<int>(hidden_.size());
    const bool ln = spec_.layer_norm;
    const Linear<float>& first = hidden_[0].linear;
    const int width0 = first.out;
    // Kernels, packed once per call. The first layer's conditioning rows only (into its slot, which
    // is larger); the x and t rows are read as they are. Layers after a LayerNorm: diag(gamma) W,
    // with c1 = gamma W and c2 = beta W + b beside them.
    SgemmPackB(Trans::kNo, cond_dim, width0, params_.value(first.w), width0,
               ws.packed_.data() + ws.packed_offset_[0]);
    for (int l = 1; l <= layers; ++l) {
      const Linear<float>& lin = l < layers ? hidden_[l].linear : output_;
      float* packed = ws.packed_.data() + ws.packed_offset_[l];
      // The Strassen path packs forms of its own and takes the scalar output as a dot product:
      // it needs only the folds below.
      // So does the bf16 path (mlp_euler_bf16.cc), whose forms are bf16.
      const bool bf16 = ws.precision_ == MatmulPrecision::kBf16Inference;
      const bool classic_forms = !ws.strassen_ && !bf16;
      if (classic_forms)
        SgemmPackB(Trans::kNo, lin.in, lin.out, params_.value(lin.w), lin.out, packed);
      if (!ln) continue;
      const float* gamma = params_.value(hidden_[l - 1].gamma);
      const float* beta = params_.value(hidden_[l - 1].beta);
      const float* w = params_.value(lin.w);
      const float* b = params_.value(lin.b);
      float* c1 = ws.fold_.data() + ws.fold_offset_[l - 1];
      float* c2 = c1 + lin.out;
      for (int j = 0; j < lin.out; ++j) {
        c1[j] = 0.0f;
        c2[j] = b[j];
      }
      for (int p = 0; p < lin.in; ++p) {
        const float* wp = w + static_cast<std::size_t>(p) * lin.out;
        for (int j = 0; j < lin.out; ++j) {
          c1[j] += gamma[p] * wp[j];
          c2[j] += beta[p] * wp[j];
        }
      }
      if (classic_forms) SgemmScalePackedRows(lin.in, lin.out, gamma, packed);
    }
    // A scalar output after a LayerNorm: a dot product with gamma_L * w_out in the last pass.
    const bool output_dot = ln && x_dim == 1;
    float* w_dot = ws.fold_.data() + ws.fold_offset_[layers];
    if (output_dot) {
      const float* gamma = params_.value(hidden_[layers - 1].gamma);
      const float* w = params_.value(output_.w);
      for (int p = 0; p < output_.in; ++p) w_dot[p] = gamma[p] * w[p];
    }
    if (ws.precision_ == MatmulPrecision::kBf16Inference) {
      IntegrateEulerBf16(input, x, rows, steps, ws);
      return;
    }
    if (ws.strassen_) {  // made for a spec StrassenEulerApplies to: LayerNorm, scalar output
      IntegrateEulerStrassen(input, x, rows, steps, ws);
      return;
    }
    const float* w_x = params_.value(first.w) + static_cast<std::size_t>(cond_dim) * width0;
    const float* w_t = w_x + static_cast<std::size_t>(x_dim) * width0;
    const std::size_t block_rows = static_cast<std::size_t>(FusedPanels()) * SgemmRowUnit();
    const std::size_t block_floats = block_rows * spec_.max_width();
    ForEachFusedBlock(
        rows, 2.0 * rows * MacsPerRow() * steps,
        [&] {
          FusedBlockBuffers& buf = ThreadFusedBuffers();
          FusedBlockBuffers::Grow(buf.a, block_floats);
          FusedBlockBuffers::Grow(buf.b, block_floats);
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
          // Statistics of the layer just computed and of the one before (ping-pong), and dots.
          EulerStats stats = EulerStatsOf(buf, block_rows);
          float** mean = stats.mean;
          float** rstd = stats.rstd;
          float* dot = stats.dot;
          for (int k = 0; k < steps; ++k) {
            float* g = buf.a.data();
            float* acc = buf.b.data();
            for (int l = 0; l < layers; ++l) {
              const int width = hidden_[l].linear.out;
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
                // The previous layer's g times this layer's (scaled) kernel; bias only without
                // LayerNorm (with it, c2 carries the bias).
                SgemmPackedSerial(n, width, hidden_[l].linear.in, g, hidden_[l].linear.in,
                                  ws.packed_.data() + ws.packed_offset_[l], 0.0f, acc, width,
                                  ln ? nullptr : params_.value(hidden_[l].linear.b));
                in.form = ln ? PreActivation::kFolded : PreActivation::kPlain;
                in.acc = acc;
                in.ld = width;
                if (ln) {
                  in.mean_prev = mean[prev];
                  in.rstd_prev = rstd[prev];
                  in.c1 = ws.fold_.data() + ws.fold_offset_[l - 1];
                  in.c2 = in.c1 + width;
                }
                std::swap(g, acc);  // this layer's g is written over its GEMM output
              }
              GeluTailOut out;
              out.g = g;
              if (ln) {
                out.mean = mean[cur];
                out.rstd = rstd[cur];
              }
              if (output_dot && l == layers - 1) {
                out.w_dot = w_dot;
                out.dot = dot;
              }
              GeluTailRows(n, width, in, out);
            }
            const int last = (layers - 1) & 1;
            if (output_dot) {
              FoldScalarOutput(n, mean[last], rstd[last], dot,
                               ws.fold_.data() + ws.fold_offset_[layers - 1], v);
            } else {
              SgemmPackedSerial(n, x_dim, output_.in, g, output_.in,
                                ws.packed_.data() + ws.packed_offset_[layers], 0.0f, v, x_dim,
                                ln ? nullptr : params_.value(output_.b));
              if (ln) {
                FoldOutputRows(n, x_dim, mean[last], rstd[last],
                               ws.fold_.data() + ws.fold_offset_[layers - 1], v);
              }
            }
            for (long i = 0; i < static_cast<long>(n) * x_dim; ++i) xb[i] += dt * v[i];
          }
        });
  }
}

template void Mlp<float>::IntegrateEuler(float*, float*, int, int, float*,
                                         InferenceWorkspace<float>&) const;
template void Mlp<double>::IntegrateEuler(double*, double*, int, int, double*,
                                          InferenceWorkspace<double>&) const;

}  // namespace dfc::nn
