// Mlp::Infer on a kBf16Inference workspace (mlp.h, matmul_precision.h): the actors' one-step
// policy forward and any other gradient-free batch. Row blocks of whole bf16 micro-tiles go
// through every layer on one thread while they stay in L2, as the float fused path does:
//   - the first layer in float (SgemmPackedSerial on the caller's float input), since rounding the
//     observation itself would lose more than the products gain;
//   - every later layer and the output layer on the bf16 GEMM (Bf16GemmPackedSerial), reading the
//     previous layer's output as GeluLayerNormRows rounded it to bf16 (h16), never a float copy;
//   - GELU and LayerNorm in float, on the GEMM's float32 output.
// Few-row calls (an actor's single row) take the same path on one thread: the packed kernel's edge
// tiles, so Infer packs the kernels on every call and InferPacked reuses them.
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
void Mlp<T>::PackBf16Kernels(InferenceWorkspace<T>& ws) const {
  if constexpr (std::is_same_v<T, float>) {
    DFC_CHECK(ws.packed16_offset_.size() == hidden_.size()) << "workspace made for another network";
    const Linear<float>& first = hidden_[0].linear;
    SgemmPackB(Trans::kNo, first.in, first.out, params_.value(first.w), first.out,
               ws.packed_.data() + ws.packed_offset_[0]);
    for (std::size_t l = 1; l <= hidden_.size(); ++l) {
      const Linear<float>& lin = l < hidden_.size() ? hidden_[l].linear : output_;
      Bf16PackB(Trans::kNo, lin.in, lin.out, params_.value(lin.w), lin.out, nullptr,
                ws.packed16_.data() + ws.packed16_offset_[l - 1]);
    }
  } else {
    (void)ws;
  }
}

template <typename T>
void Mlp<T>::InferBf16(const float* x, int rows, float* y, InferenceWorkspace<T>& ws) const {
  if constexpr (std::is_same_v<T, float>) {
    const int unit = Bf16RowUnit();
    const std::size_t block_rows = static_cast<std::size_t>(FusedPanels()) * unit;
    const std::size_t block_floats = block_rows * spec_.max_width();
    const std::size_t block_bf16 = block_rows * Bf16Stride(spec_.max_width());
    ForEachFusedBlock(
        rows, 2.0 * rows * MacsPerRow(),
        [&] {
          FusedBlockBuffers& buf = ThreadFusedBuffers();
          FusedBlockBuffers::Grow(buf.a, block_floats);
          FusedBlockBuffers::Grow(buf.a16, block_bf16);
          SgemmReserveSerial();
        },
        [&](int r0, int n) {
          FusedBlockBuffers& buf = ThreadFusedBuffers();
          float* z = buf.a.data();
          Bf16* h16 = buf.a16.data();
          const float* in = x + static_cast<std::size_t>(r0) * spec_.input_dim;
          for (std::size_t l = 0; l < hidden_.size(); ++l) {
            const Hidden& layer = hidden_[l];
            const int width = layer.linear.out;
            const int ld_in = Bf16Stride(layer.linear.in);
            if (l == 0) {
              SgemmPackedSerial(n, width, layer.linear.in, in, spec_.input_dim,
                                ws.packed_.data() + ws.packed_offset_[0], 0.0f, z, width,
                                params_.value(layer.linear.b));
            } else {
              Bf16GemmPackedSerial(n, width, ld_in, h16, ld_in,
                                   ws.packed16_.data() + ws.packed16_offset_[l - 1], 0.0f, z, width,
                                   params_.value(layer.linear.b));
            }
            GeluLayerNormOut out;
            out.h = z;
            out.h16 = h16;  // the GEMM above has read all of h16: overwritten in place
            out.ld16 = Bf16Stride(width);
            if (spec_.layer_norm) {
              out.gamma = params_.value(layer.gamma);
              out.beta = params_.value(layer.beta);
            }
            GeluLayerNormRows(n, width, z, out);
          }
          const int ld_in = Bf16Stride(output_.in);
          Bf16GemmPackedSerial(n, output_.out, ld_in, h16, ld_in,
                               ws.packed16_.data() + ws.packed16_offset_[hidden_.size() - 1], 0.0f,
                               y + static_cast<std::size_t>(r0) * output_.out, output_.out,
                               params_.value(output_.b));
        },
        /*thread_independent=*/false, unit);
  } else {
    (void)x;
    (void)rows;
    (void)y;
    (void)ws;
  }
}

template void Mlp<float>::PackBf16Kernels(InferenceWorkspace<float>&) const;
template void Mlp<double>::PackBf16Kernels(InferenceWorkspace<double>&) const;
template void Mlp<float>::InferBf16(const float*, int, float*, InferenceWorkspace<float>&) const;
template void Mlp<double>::InferBf16(const float*, int, float*, InferenceWorkspace<double>&) const;

}  // namespace dfc::nn
