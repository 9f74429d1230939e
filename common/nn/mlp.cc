#include "common/nn/mlp.h"

#include <omp.h>

#include <algorithm>
#include <cstring>
#include <sstream>
#include <type_traits>
#include <utility>

#include "common/check.h"
#include "common/nn/fused_blocks.h"
#include "common/nn/gelu.h"
#include "common/nn/gelu_tail.h"
#include "common/nn/init.h"
#include "common/nn/layer_norm.h"
#include "common/nn/row_blocks.h"
#include "common/nn/strassen.h"
#include "common/parallel.h"

namespace dfc::nn {

namespace {
// Calls of at most this many rows take the layered path (Sgemm's few-row kernel, as Forward).
constexpr int kFewRows = 4;

// A hidden layer's element-wise forward over n rows of width values: h = gelu(z), LayerNorm
// when gamma is not null, and the training caches that are not null (dgelu may be z). float goes
// through GeluLayerNormRows in every path, so fused, layered, training and inference agree
// bitwise; double through gelu.h's and layer_norm.h's row kernels.
template <typename T>
void HiddenActivation(int n, int width, T* z, T* h, T* dgelu, const T* gamma, const T* beta,
                      T* xhat, T* rstd) {
  if constexpr (std::is_same_v<T, float>) {
    GeluLayerNormRows(
        n, width, z,
        {.h = h, .dgelu = dgelu, .gamma = gamma, .beta = beta, .xhat = xhat, .rstd = rstd});
  } else {
    for (int i = 0; i < n; ++i) {
      const std::size_t off = static_cast<std::size_t>(i) * width;
      GeluForward(z + off, width, h + off, dgelu != nullptr ? dgelu + off : nullptr);
      if (gamma != nullptr) {
        const T r = LayerNormRowForward(h + off, width, gamma, beta,
                                        xhat != nullptr ? xhat + off : nullptr, h + off);
        if (rstd != nullptr) rstd[i] = r;
      }
    }
  }
}
}  // namespace

std::string MlpSpec::DebugString() const {
  std::ostringstream out;
  out << input_dim << " -> [";
  for (std::size_t i = 0; i < hidden.size(); ++i) {
    std::size_t run = 1;
    while (i + run < hidden.size() && hidden[i + run] == hidden[i]) ++run;
    out << (i > 0 ? ", " : "") << hidden[i];
    if (run > 1) out << "x" << run;
    i += run - 1;
  }
  out << (layer_norm ? ", LN" : "") << "] -> " << output_dim;
  return out.str();
}

int MlpSpec::max_width() const {
  int width = std::max(input_dim, output_dim);
  for (int h : hidden) width = std::max(width, h);
  return width;
}

template <typename T>
Mlp<T>::Mlp(MlpSpec spec, std::uint64_t seed) : spec_(std::move(spec)) {
  DFC_CHECK(spec_.input_dim > 0 && spec_.output_dim > 0)
      << "MLP dims must be positive: " << spec_.DebugString();
  int in = spec_.input_dim;
  for (int width : spec_.hidden) {
    DFC_CHECK(width > 0) << "hidden width must be positive: " << spec_.DebugString();
    Hidden layer;
    layer.linear = Linear<T>::Reserve(params_, in, width);
    if (spec_.layer_norm) {
      layer.gamma = params_.Reserve(width);
      layer.beta = params_.Reserve(width);
    }
    hidden_.push_back(layer);
    in = width;
  }
  output_ = Linear<T>::Reserve(params_, in, spec_.output_dim);
  params_.Allocate();

  Rng rng(seed);
  for (const Hidden& layer : hidden_) {
    GlorotUniform(rng, layer.linear.in, layer.linear.out, params_.value(layer.linear.w));
    if (spec_.layer_norm) std::fill_n(params_.value(layer.gamma), layer.linear.out, T(1));
  }
  GlorotUniform(rng, output_.in, output_.out, params_.value(output_.w));
  // Biases and LayerNorm offsets stay at the buffer's zero fill.
}

template <typename T>
MlpWorkspace<T> Mlp<T>::MakeWorkspace(int max_rows) const {
  DFC_CHECK(max_rows > 0) << "workspace needs at least one row";
  MlpWorkspace<T> ws;
  ws.max_rows_ = max_rows;
  const std::size_t rows = static_cast<std::size_t>(max_rows);
  for (const Hidden& layer : hidden_) {
    typename MlpWorkspace<T>::Layer cache;
    const std::size_t n = rows * layer.linear.out;
    cache.z_dgelu = AlignedBuffer<T>(n);
    cache.h = AlignedBuffer<T>(n);
    if (spec_.layer_norm) {
      cache.xhat = AlignedBuffer<T>(n);
      cache.rstd = AlignedBuffer<T>(rows);
    }
    ws.layers_.push_back(std::move(cache));
  }
  ws.output_ = AlignedBuffer<T>(rows * spec_.output_dim);
  const std::size_t width = static_cast<std::size_t>(spec_.max_width());
  ws.grad_a_ = AlignedBuffer<T>(rows * width);
  ws.grad_b_ = AlignedBuffer<T>(rows * width);
  ws.partials_ = AlignedBuffer<T>(static_cast<std::size_t>(RowBlockCount(max_rows)) * 3 * width);
  if constexpr (std::is_same_v<T, float>) {
    ws.packed_ = AlignedBuffer<float>(PackedLayout(&ws.packed_offset_));
    if (max_rows >= kFusedBackwardRows && !hidden_.empty()) {
      ws.packed_t_ = AlignedBuffer<float>(TransposedLayout(&ws.packed_t_offset_));
      std::size_t largest = static_cast<std::size_t>(output_.in) * output_.out;
      for (const Hidden& layer : hidden_)
        largest = std::max(largest, static_cast<std::size_t>(layer.linear.in) * layer.linear.out);
      ws.lanes_ = AlignedBuffer<float>(2 * largest);
    }
  }
  return ws;
}

template <typename T>
InferenceWorkspace<T> Mlp<T>::MakeInferenceWorkspace(int max_rows, MatmulAlgorithm algorithm,
                                                     MatmulPrecision precision) const {
  DFC_CHECK(max_rows > 0) << "workspace needs at least one row";
  InferenceWorkspace<T> ws;
  ws.max_rows_ = max_rows;
  // float: the ping-pong buffers serve only the few-row path; larger calls run fused.
  const int layered_rows = std::is_same_v<T, float> ? std::min(max_rows, kFewRows) : max_rows;
  const std::size_t n = static_cast<std::size_t>(layered_rows) * spec_.max_width();
  ws.a_ = AlignedBuffer<T>(n);
  ws.b_ = AlignedBuffer<T>(n);
  if constexpr (std::is_same_v<T, float>) {
    ws.packed_ = AlignedBuffer<float>(PackedLayout(&ws.packed_offset_));
    std::size_t fold = 0;
    for (std::size_t l = 1; l <= hidden_.size(); ++l) {
      ws.fold_offset_.push_back(fold);
      fold +=
          2 * static_cast<std::size_t>(l < hidden_.size() ? hidden_[l].linear.out : output_.out);
    }
    ws.fold_offset_.push_back(fold);
    fold += static_cast<std::size_t>(output_.in);
    ws.fold_ = AlignedBuffer<float>(fold);
    // (a network without hidden layers has no product that reads an activation: float)
    ws.precision_ = hidden_.empty() ? MatmulPrecision::kFp32 : EffectivePrecision(precision);
    if (ws.precision_ == MatmulPrecision::kBf16Inference) {
      // Layers 1.. and the output layer in the bf16 GEMM's packed form; no Strassen forms (the
      // bf16 workspace integrates classically).
      std::size_t total = 0;
      for (std::size_t l = 1; l <= hidden_.size(); ++l) {
        const auto& lin = l < hidden_.size() ? hidden_[l].linear : output_;
        ws.packed16_offset_.push_back(total);
        total += Bf16PackedBSize(lin.in, lin.out);
      }
      ws.packed16_ = AlignedBuffer<Bf16>(total);
    } else if (algorithm == MatmulAlgorithm::kStrassen && StrassenEulerApplies(spec_)) {
      const int w = hidden_[0].linear.out;
      ws.strassen_ = true;
      ws.strassen_forms_ = AlignedBuffer<float>((hidden_.size() - 1) * StrassenPackedBSize(w, w));
      ws.strassen_scratch_ = AlignedBuffer<float>(StrassenPackScratchSize(w, w));
    }
  }
  return ws;
}

bool StrassenEulerApplies(const MlpSpec& spec) {
  if (!StrassenTailAvailable() || spec.hidden.size() < 2 || !spec.layer_norm) return false;
  if (spec.output_dim != 1) return false;
  for (const int w : spec.hidden) {
    if (w != spec.hidden[0]) return false;
  }
  return StrassenPays(spec.hidden[0]);
}

template <typename T>
const T* Mlp<T>::Forward(const T* x, int rows, MlpWorkspace<T>& ws) const {
  DFC_CHECK(rows > 0 && rows <= ws.max_rows_)
      << "Forward of " << rows << " rows on a workspace sized for " << ws.max_rows_;
  DFC_CHECK(ws.layers_.size() == hidden_.size()) << "workspace made for another network";
  ws.rows_ = rows;
  ws.input_ = x;
  if constexpr (std::is_same_v<T, float>) {
    if (rows > kFewRows) {
      ForwardFused(x, rows, ws);
      return ws.output_.data();
    }
  }
  const T* in = x;
  for (std::size_t l = 0; l < hidden_.size(); ++l) {
    const Hidden& layer = hidden_[l];
    auto& cache = ws.layers_[l];
    const int width = layer.linear.out;
    layer.linear.Forward(params_, in, rows, cache.z_dgelu.data());
    const T* gamma = spec_.layer_norm ? params_.value(layer.gamma) : nullptr;
    const T* beta = spec_.layer_norm ? params_.value(layer.beta) : nullptr;
    ForEachRowBlock(rows, [&](int, int begin, int end) {
      const std::size_t off = static_cast<std::size_t>(begin) * width;
      T* z = cache.z_dgelu.data() + off;
      // h = gelu(z), z <- gelu'(z), LayerNorm of h
      HiddenActivation(end - begin, width, z, cache.h.data() + off, z, gamma, beta,
                       gamma != nullptr ? cache.xhat.data() + off : nullptr,
                       gamma != nullptr ? cache.rstd.data() + begin : nullptr);
    });
    in = cache.h.data();
  }
  output_.Forward(params_, in, rows, ws.output_.data());
  return ws.output_.data();
}

template <typename T>
void Mlp<T>::ForwardFused(const float* x, int rows, MlpWorkspace<T>& ws) const {
  if constexpr (std::is_same_v<T, float>) {
    PackKernels(ws.packed_.data(), ws.packed_offset_);
    ForEachFusedBlock(
        rows, 2.0 * rows * MacsPerRow(), [] { SgemmReserveSerial(); },
        [&](int r0, int n) {
          // The block's rows of every cache, layer after layer: each GEMM reads the previous
          // layer's h while it is still in L2, and GELU / LayerNorm read z straight after it.
          const float* in = x + static_cast<std::size_t>(r0) * spec_.input_dim;
          int ld = spec_.input_dim;
          for (std::size_t l = 0; l < hidden_.size(); ++l) {
            const Hidden& layer = hidden_[l];
            auto& cache = ws.layers_[l];
            const int width = layer.linear.out;
            const std::size_t off = static_cast<std::size_t>(r0) * width;
            float* z = cache.z_dgelu.data() + off;
            float* h = cache.h.data() + off;
            SgemmPackedSerial(n, width, layer.linear.in, in, ld,
                              ws.packed_.data() + ws.packed_offset_[l], 0.0f, z, width,
                              params_.value(layer.linear.b));
            const float* gamma = spec_.layer_norm ? params_.value(layer.gamma) : nullptr;
            const float* beta = spec_.layer_norm ? params_.value(layer.beta) : nullptr;
            HiddenActivation(n, width, z, h, z, gamma, beta,
                             gamma != nullptr ? cache.xhat.data() + off : nullptr,
                             gamma != nullptr ? cache.rstd.data() + r0 : nullptr);
            in = h;
            ld = width;
          }
          SgemmPackedSerial(n, output_.out, output_.in, in, ld,
                            ws.packed_.data() + ws.packed_offset_[hidden_.size()], 0.0f,
                            ws.output_.data() + static_cast<std::size_t>(r0) * output_.out,
                            output_.out, params_.value(output_.b));
        });
  }
}

template <typename T>
void Mlp<T>::Backward(const T* dy, MlpWorkspace<T>& ws, T* dx, GradMode mode) {
  DFC_CHECK(ws.input_ != nullptr) << "Backward without a Forward on this workspace";
  const int rows = ws.rows_;
  const bool accumulate = mode == GradMode::kAccumulate;
  if constexpr (std::is_same_v<T, float>) {
    if (rows >= kFusedBackwardRows && !hidden_.empty()) {
      BackwardFused(dy, ws, dx, accumulate);
      return;
    }
  }
  const int blocks = RowBlockCount(rows);
  const long width_stride = spec_.max_width();

  const T* last_in = hidden_.empty() ? ws.input_ : ws.layers_.back().h.data();
  if (accumulate) {
    output_.AccumulateWeightGrad(params_, last_in, dy, rows);
    AccumulateColumnSums(dy, rows, output_.out, output_.out, ws.partials_.data(),
                         params_.grad(output_.b));
  }
  if (hidden_.empty()) {
    if (dx != nullptr) output_.InputGrad(params_, dy, rows, dx);
    return;
  }
  T* grad = ws.grad_a_.data();
  T* spare = ws.grad_b_.data();
  output_.InputGrad(params_, dy, rows, grad);

  for (int l = static_cast<int>(hidden_.size()) - 1; l >= 0; --l) {
    const Hidden& layer = hidden_[l];
    T* partials = ws.partials_.data();  // per block: [db | dgamma | dbeta]
    ForEachRowBlock(rows, [&](int blk, int begin, int end) {
      HiddenBackwardRows(l, ws, begin, end, grad, partials + blk * 3 * width_stride, accumulate);
    });
    if (accumulate) AddHiddenPartials(l, partials, blocks);
    const T* in = l == 0 ? ws.input_ : ws.layers_[l - 1].h.data();
    if (accumulate) layer.linear.AccumulateWeightGrad(params_, in, grad, rows);
    if (l > 0) {
      layer.linear.InputGrad(params_, grad, rows, spare);
      std::swap(grad, spare);
    } else if (dx != nullptr) {
      layer.linear.InputGrad(params_, grad, rows, dx);
    }
  }
}

template <typename T>
void Mlp<T>::HiddenBackwardRows(int l, const MlpWorkspace<T>& ws, int begin, int end, T* grad,
                                T* part, bool accumulate) const {
  const Hidden& layer = hidden_[l];
  const auto& cache = ws.layers_[l];
  const int width = layer.linear.out;
  const long stride = spec_.max_width();
  const T* gamma = spec_.layer_norm ? params_.value(layer.gamma) : nullptr;
  T* db = part;
  T* dgamma = part + stride;
  T* dbeta = part + 2 * stride;
  if (accumulate) std::memset(static_cast<void*>(part), 0, sizeof(T) * 3 * stride);
  if constexpr (std::is_same_v<T, float>) {
    const std::size_t off = static_cast<std::size_t>(begin) * width;
    GeluLayerNormBackwardRows(end - begin, width, grad + off,
                              {.dgelu = cache.z_dgelu.data() + off,
                               .gamma = gamma,
                               .xhat = gamma != nullptr ? cache.xhat.data() + off : nullptr,
                               .rstd = gamma != nullptr ? cache.rstd.data() + begin : nullptr,
                               .db = accumulate ? db : nullptr,
                               .dgamma = accumulate ? dgamma : nullptr,
                               .dbeta = accumulate ? dbeta : nullptr});
    return;
  }
  for (int i = begin; i < end; ++i) {
    const std::size_t off = static_cast<std::size_t>(i) * width;
    T* g = grad + off;  // dL/dh on entry, dL/dz on exit
    if (gamma != nullptr) {
      LayerNormRowBackward(g, cache.xhat.data() + off, cache.rstd[i], gamma, width, g,
                           accumulate ? dgamma : nullptr, accumulate ? dbeta : nullptr);
    }
    GeluBackward(g, cache.z_dgelu.data() + off, width, g);
    if (accumulate) {
      for (int j = 0; j < width; ++j) db[j] += g[j];
    }
  }
}

template <typename T>
void Mlp<T>::AddHiddenPartials(int l, const T* partials, int blocks) {
  const Hidden& layer = hidden_[l];
  const int width = layer.linear.out;
  const long stride = 3L * spec_.max_width();
  AddPartials(partials, blocks, width, stride, params_.grad(layer.linear.b));
  if (spec_.layer_norm) {
    AddPartials(partials + stride / 3, blocks, width, stride, params_.grad(layer.gamma));
    AddPartials(partials + 2 * stride / 3, blocks, width, stride, params_.grad(layer.beta));
  }
}

template <typename T>
void Mlp<T>::SplitWeightGrad(const Linear<T>& lin, const float* x, const float* dz, int rows,
                             MlpWorkspace<T>& ws) {
  if constexpr (std::is_same_v<T, float>) {
    // dW += x^T dz as two products over fixed halves of the rows, one per thread with no barrier
    // between them (the two-thread product splits C's 37 row panels 19 / 18 and meets at a barrier
    // per k block), added in a fixed order: the same bits on any thread count.
    const int half = rows / 2;
    const std::size_t size = static_cast<std::size_t>(lin.in) * lin.out;
    float* lane0 = ws.lanes_.data();
    float* lane1 = lane0 + size;
    auto product = [&](int r0, int n, float* c) {
      Sgemm(Trans::kYes, Trans::kNo, lin.in, lin.out, n, 1.0f,
            x + static_cast<std::size_t>(r0) * lin.in, lin.in,
            dz + static_cast<std::size_t>(r0) * lin.out, lin.out, 0.0f, c, lin.out);
    };
    dfc::RunSideBySide([&] { product(0, half, lane0); },
                       [&] { product(half, rows - half, lane1); });
    float* dw = params_.grad(lin.w);
    dfc::ForEachElementChunk(static_cast<long>(size), [&](long begin, long end) {
      for (long i = begin; i < end; ++i) dw[i] += lane0[i] + lane1[i];
    });
  } else {
    (void)lin;
    (void)x;
    (void)dz;
    (void)rows;
    (void)ws;
  }
}

template <typename T>
void Mlp<T>::BackwardFused(const float* dy, MlpWorkspace<T>& ws, float* dx, bool accumulate) {
  if constexpr (std::is_same_v<T, float>) {
    const int rows = ws.rows_;
    const int layers = static_cast<int>(hidden_.size());
    const long width_stride = spec_.max_width();
    const float* packed = ws.packed_t_.data();
    const std::vector<std::size_t>& offset = ws.packed_t_offset_;
    PackTransposedKernels(ws.packed_t_.data(), offset, dx != nullptr);
    if (accumulate) {
      output_.AccumulateWeightGrad(params_, ws.layers_.back().h.data(), dy, rows);
      AccumulateColumnSums(dy, rows, output_.out, output_.out, ws.partials_.data(),
                           params_.grad(output_.b));
    }
    const int blocks = FixedBlockCount(rows);
    // upper: dLoss / d(pre-activation) of the layer above (dy for the output layer), complete;
    // the pass over layer l writes its own into `grad`, block by block.
    const float* upper = dy;
    float* grad = ws.grad_a_.data();
    float* spare = ws.grad_b_.data();
    for (int l = layers - 1; l >= 0; --l) {
      const Hidden& layer = hidden_[l];
      const Linear<T>& above = l + 1 < layers ? hidden_[l + 1].linear : output_;
      const float* above_t = packed + offset[l + 1];
      const int width = layer.linear.out;
      float* partials = ws.partials_.data();  // per block: [db | dgamma | dbeta]
      ForEachFixedBlock(
          rows, 2.0 * rows * above.in * above.out, [] { SgemmReserveSerial(); },
          [&](int blk, int r0, int n) {
            const std::size_t off = static_cast<std::size_t>(r0) * width;
            // dL/dh of the block's rows, then (in place, while they are in L2) dL/dz.
            SgemmPackedSerial(n, width, above.out, upper + static_cast<std::size_t>(r0) * above.out,
                              above.out, above_t, 0.0f, grad + off, width);
            HiddenBackwardRows(l, ws, r0, r0 + n, grad, partials + blk * 3 * width_stride,
                               accumulate);
          });
      if (accumulate) {
        AddHiddenPartials(l, partials, blocks);
        // The layer above's kernel gradient (its input is this layer's output h).
        if (l + 1 < layers) SplitWeightGrad(above, ws.layers_[l].h.data(), upper, rows, ws);
      }
      upper = grad;
      std::swap(grad, spare);
    }
    const Linear<T>& first = hidden_[0].linear;
    if (accumulate) SplitWeightGrad(first, ws.input_, upper, rows, ws);
    if (dx != nullptr) {
      ForEachFixedBlock(
          rows, 2.0 * rows * first.in * first.out, [] { SgemmReserveSerial(); },
          [&](int, int r0, int n) {
            SgemmPackedSerial(
                n, first.in, first.out, upper + static_cast<std::size_t>(r0) * first.out, first.out,
                packed + offset[0], 0.0f, dx + static_cast<std::size_t>(r0) * first.in, first.in);
          });
    }
  } else {
    (void)dy;
    (void)ws;
    (void)dx;
    (void)accumulate;
  }
}

template <typename T>
void Mlp<T>::Infer(const T* x, int rows, T* y, InferenceWorkspace<T>& ws) const {
  // The bf16 path packs for any row count (its few-row calls run the packed kernel too).
  if (std::is_same_v<T, float> &&
      (rows > kFewRows || ws.precision_ == MatmulPrecision::kBf16Inference)) {
    PackForInference(ws);
  }
  InferPacked(x, rows, y, ws);
}

template <typename T>
std::size_t Mlp<T>::PackedLayout(std::vector<std::size_t>* offsets) const {
  offsets->clear();
  std::size_t total = 0;
  for (const Hidden& layer : hidden_) {
    offsets->push_back(total);
    total += SgemmPackedBSize(layer.linear.in, layer.linear.out);
  }
  offsets->push_back(total);
  return total + SgemmPackedBSize(output_.in, output_.out);
}

template <typename T>
std::size_t Mlp<T>::TransposedLayout(std::vector<std::size_t>* offsets) const {
  offsets->clear();
  std::size_t total = 0;
  for (const Hidden& layer : hidden_) {
    offsets->push_back(total);
    total += SgemmPackedBSize(layer.linear.out, layer.linear.in);
  }
  offsets->push_back(total);
  return total + SgemmPackedBSize(output_.out, output_.in);
}

template <typename T>
void Mlp<T>::PackTransposedKernels(float* packed, const std::vector<std::size_t>& offsets,
                                   bool with_first) const {
  if constexpr (std::is_same_v<T, float>) {
    DFC_CHECK(offsets.size() == hidden_.size() + 1) << "workspace made for another network";
    const int layers = static_cast<int>(hidden_.size()) + 1;
    auto pack = [&](long unit) {
      const int l = static_cast<int>(unit % layers), part = static_cast<int>(unit / layers);
      if (l == 0 && !with_first) return;
      const Linear<T>& lin = l < static_cast<int>(hidden_.size()) ? hidden_[l].linear : output_;
      // op(B) = W^T (out x in) of the kernel W stored in x out.
      SgemmPackB(Trans::kYes, lin.out, lin.in, params_.value(lin.w), lin.out, packed + offsets[l],
                 part, 2);
    };
    dfc::MaybeParallelFor(2L * layers, params_.values().size() > (1u << 18), pack);
  } else {
    (void)packed;
    (void)offsets;
    (void)with_first;
  }
}

template <typename T>
void Mlp<T>::PackKernels(float* packed, const std::vector<std::size_t>& offsets) const {
  if constexpr (std::is_same_v<T, float>) {
    DFC_CHECK(offsets.size() == hidden_.size() + 1) << "workspace made for another network";
    const int layers = static_cast<int>(hidden_.size()) + 1;
    auto pack = [&](long unit) {
      const int l = static_cast<int>(unit % layers), part = static_cast<int>(unit / layers);
      const Linear<T>& lin = l < static_cast<int>(hidden_.size()) ? hidden_[l].linear : output_;
      SgemmPackB(Trans::kNo, lin.in, lin.out, params_.value(lin.w), lin.out, packed + offsets[l],
                 part, 2);
    };
    // Two shares per layer: the copy is ~1 MB per 512-wide layer, worth both cores when the
    // network is large (the threshold keeps a parallel region out of the small actors' calls).
    dfc::MaybeParallelFor(2L * layers, params_.values().size() > (1u << 18), pack);
  } else {
    (void)packed;
    (void)offsets;
  }
}

template <typename T>
void Mlp<T>::PackForInference(InferenceWorkspace<T>& ws) const {
  if constexpr (std::is_same_v<T, float>) {
    if (ws.precision_ == MatmulPrecision::kBf16Inference) {
      PackBf16Kernels(ws);
    } else {
      PackKernels(ws.packed_.data(), ws.packed_offset_);
    }
  }
}

template <typename T>
void Mlp<T>::InferPacked(const T* x, int rows, T* y, InferenceWorkspace<T>& ws) const {
  DFC_CHECK(rows > 0 && rows <= ws.max_rows_)
      << "Infer of " << rows << " rows on a workspace sized for " << ws.max_rows_;
  if constexpr (std::is_same_v<T, float>) {
    if (ws.precision_ == MatmulPrecision::kBf16Inference) {
      InferBf16(x, rows, y, ws);
      return;
    }
    if (rows > kFewRows) {
      InferFused(x, rows, y, ws);
      return;
    }
  }
  InferLayered(x, rows, y, ws);
}

FusedBlockBuffers& ThreadFusedBuffers() {
  thread_local FusedBlockBuffers buffers;
  return buffers;
}

template <typename T>
void Mlp<T>::FusedTail(int l, float* h, int n) const {
  if constexpr (std::is_same_v<T, float>) {
    const Hidden& layer = hidden_[l];
    const int width = layer.linear.out;
    const float* gamma = spec_.layer_norm ? params_.value(layer.gamma) : nullptr;
    const float* beta = spec_.layer_norm ? params_.value(layer.beta) : nullptr;
    HiddenActivation(n, width, h, h, static_cast<float*>(nullptr), gamma, beta,
                     static_cast<float*>(nullptr), static_cast<float*>(nullptr));
  }
}

template <typename T>
void Mlp<T>::FusedFrom(int first, const float* in, int ld, int n, float* y,
                       const InferenceWorkspace<T>& ws) const {
  if constexpr (std::is_same_v<T, float>) {
    float* out = ThreadFusedBuffers().a.data();
    float* next = ThreadFusedBuffers().b.data();
    if (in == out) std::swap(out, next);  // the caller's input is already in buffer a
    for (std::size_t l = first; l < hidden_.size(); ++l) {
      const Hidden& layer = hidden_[l];
      const int width = layer.linear.out;
      SgemmPackedSerial(n, width, layer.linear.in, in, ld, ws.packed_.data() + ws.packed_offset_[l],
                        0.0f, out, width, params_.value(layer.linear.b));
      FusedTail(static_cast<int>(l), out, n);
      in = out;
      ld = width;
      std::swap(out, next);
    }
    SgemmPackedSerial(n, output_.out, output_.in, in, ld,
                      ws.packed_.data() + ws.packed_offset_[hidden_.size()], 0.0f, y, output_.out,
                      params_.value(output_.b));
  }
}

template <typename T>
void Mlp<T>::InferFused(const float* x, int rows, float* y, InferenceWorkspace<T>& ws) const {
  if constexpr (std::is_same_v<T, float>) {
    const std::size_t block_floats =
        static_cast<std::size_t>(FusedPanels()) * SgemmRowUnit() * spec_.max_width();
    ForEachFusedBlock(
        rows, 2.0 * rows * MacsPerRow(),
        [&] {
          FusedBlockBuffers::Grow(ThreadFusedBuffers().a, block_floats);
          FusedBlockBuffers::Grow(ThreadFusedBuffers().b, block_floats);
          SgemmReserveSerial();
        },
        [&](int r0, int n) {
          FusedFrom(0, x + static_cast<std::size_t>(r0) * spec_.input_dim, spec_.input_dim, n,
                    y + static_cast<std::size_t>(r0) * output_.out, ws);
        });
  }
}

template <typename T>
void Mlp<T>::InferLayered(const T* x, int rows, T* y, InferenceWorkspace<T>& ws) const {
  const T* in = x;
  T* out = ws.a_.data();
  T* next = ws.b_.data();
  for (const Hidden& layer : hidden_) {
    const int width = layer.linear.out;
    layer.linear.Forward(params_, in, rows, out);
    const T* gamma = spec_.layer_norm ? params_.value(layer.gamma) : nullptr;
    const T* beta = spec_.layer_norm ? params_.value(layer.beta) : nullptr;
    ForEachRowBlock(rows, [&](int, int begin, int end) {
      T* h = out + static_cast<std::size_t>(begin) * width;
      HiddenActivation(end - begin, width, h, h, static_cast<T*>(nullptr), gamma, beta,
                       static_cast<T*>(nullptr), static_cast<T*>(nullptr));
    });
    in = out;
    std::swap(out, next);
  }
  output_.Forward(params_, in, rows, y);
}

template <typename T>
double Mlp<T>::MacsPerRow() const {
  double macs = 0;
  for (const Hidden& layer : hidden_) macs += double(layer.linear.in) * layer.linear.out;
  return macs + double(output_.in) * output_.out;
}

template class Mlp<float>;
template class Mlp<double>;

}  // namespace dfc::nn
