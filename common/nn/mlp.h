// Mlp<T>: FQL's MLP. Every hidden layer is Dense -> GELU (tanh) -> LayerNorm (when enabled; FQL
// enables it for critics only), and the output layer is a plain Dense (docs/readings.md F1).
// Glorot-uniform kernels, zero biases, LayerNorm scale 1 and bias 0, from a seed.
//
// Ownership: an Mlp owns its parameters and gradients (one ParamSet). Activations live in
// workspaces the caller creates once for the largest batch (MakeWorkspace / MakeInferenceWorkspace)
// and reuses: Forward, Backward and Infer allocate nothing.
//
// Call order for training: ZeroGrad (when starting a new accumulation) -> Forward -> Backward.
// Forward caches what Backward needs in the workspace and remembers the input pointer, so the input
// must stay alive and unchanged until Backward. Infer keeps no caches (ODE integration, actors).
//
// Speed (float): Forward, Infer and IntegrateEuler are fused: rows go in blocks of whole GEMM
// micro-tiles through every layer while the block is in L2 (fused_blocks.h), with the kernels
// packed once per call into the workspace; Backward of kFusedBackwardRows rows or more goes layer
// by layer, each block's input-gradient product then its element-wise backward. Inside a parallel
// region (RunSideBySide) every call runs on the calling thread.
//
// Thread-safety: Forward, Infer and IntegrateEuler are const and may run concurrently on distinct
// workspaces; Backward writes the gradients and needs exclusive access. Each call uses OpenMP
// internally and gives bitwise-identical results for any thread count.
//
// Instantiated for float (the fast path) and double (finite-difference gradient checks).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "common/aligned_buffer.h"
#include "common/nn/gemm_bf16.h"
#include "common/nn/linear.h"
#include "common/nn/matmul_precision.h"
#include "common/nn/param_set.h"

namespace dfc::nn {

struct MlpSpec {
  int input_dim = 0;
  std::vector<int> hidden;  // widths of the hidden layers, e.g. {512, 512, 512, 512}
  int output_dim = 0;
  bool layer_norm = false;  // LayerNorm after the GELU of every hidden layer

  std::string DebugString() const;  // "39 -> [512x4, LN] -> 1"
  int max_width() const;            // the widest of input, hidden and output
};

// Backward calls of at least this many rows take the fused path (float): below it the blocks are
// too few to share out evenly, and the layered products split each layer exactly in two.
inline constexpr int kFusedBackwardRows = 1024;

// Whether Backward accumulates parameter gradients or only propagates the input gradient (for a
// frozen network, e.g. the critic inside the actor's loss).
enum class GradMode { kAccumulate, kInputOnly };

// How IntegrateEuler (float) multiplies a row block by its hidden layers' kernels: the classical
// kernel, or one level of Strassen's algorithm (strassen.h: seven half-size products instead of
// eight, their sums formed inside the element-wise pass; a slightly larger rounding error). Chosen
// per inference workspace; kStrassen applies where StrassenEulerApplies, else it runs classic.
// Infer and Forward always use the classical kernel.
enum class MatmulAlgorithm { kClassic, kStrassen };

// Whether IntegrateEuler's Strassen path takes a float network of this spec on the active kernel
// set (one where it was measured to pay: StrassenTailAvailable): at least two hidden layers of one
// width that StrassenPays for, LayerNorm, and a scalar output (DFC's return field at the paper's
// size).
bool StrassenEulerApplies(const MlpSpec& spec);

template <typename T>
class Mlp;

// Activations cached by Mlp::Forward for Mlp::Backward, sized once for max_rows.
template <typename T>
class MlpWorkspace {
 public:
  int max_rows() const { return max_rows_; }
  // Output of the last Forward (rows x output_dim).
  const T* output() const { return output_.data(); }

 private:
  friend class Mlp<T>;
  struct Layer {
    AlignedBuffer<T> z_dgelu;  // pre-activation z, overwritten by gelu'(z) in the forward pass
    AlignedBuffer<T> xhat;     // LayerNorm's normalised input (LayerNorm only)
    AlignedBuffer<T> rstd;     // LayerNorm's 1/sqrt(var + eps) per row (LayerNorm only)
    AlignedBuffer<T> h;        // the layer's output, the next layer's input
  };
  int max_rows_ = 0;
  int rows_ = 0;
  const T* input_ = nullptr;
  std::vector<Layer> layers_;
  AlignedBuffer<T> output_;
  AlignedBuffer<T> grad_a_, grad_b_;  // ping-pong gradient buffers, max_rows x max_width
  AlignedBuffer<T> partials_;         // per-row-block partial sums for bias / LayerNorm grads
  AlignedBuffer<float> packed_;       // float only: the kernels packed for the fused forward
  std::vector<std::size_t> packed_offset_;
  // float, max_rows >= kFusedBackwardRows only: every layer's transposed kernel W^T packed for the
  // fused backward's input-gradient products (hidden layers, then the output layer).
  AlignedBuffer<float> packed_t_;
  std::vector<std::size_t> packed_t_offset_;
  AlignedBuffer<float> lanes_;  // the fused backward's two partial kernel gradients
};

// What Mlp::Infer needs, sized once for max_rows. float: every layer's kernel in the GEMM's packed
// form (packed by Infer / PackForInference) and ping-pong buffers for the few-row path; the row
// blocks of the fused path live in per-thread buffers of the nn core. double: two ping-pong
// activation buffers of max_rows rows.
//
// Precision (float only; matmul_precision.h): a workspace made for kBf16Inference where
// Bf16Available() keeps kBf16Inference and runs Infer's and IntegrateEuler's products whose input
// is a hidden activation (layers 1.. and the output layer) on the bf16 GEMM, the first layer (it
// reads the caller's float input) and everything element-wise in float; anywhere else it keeps
// kFp32 and runs the float path bit for bit. precision() says which, so callers can log a
// fallback. A bf16 workspace runs IntegrateEuler classically (no Strassen: docs/performance.md,
// "bf16 inference", has the measurements).
template <typename T>
class InferenceWorkspace {
 public:
  int max_rows() const { return max_rows_; }
  // The precision this workspace runs: the request, or kFp32 where bf16 is not available.
  MatmulPrecision precision() const { return precision_; }

 private:
  friend class Mlp<T>;
  int max_rows_ = 0;
  AlignedBuffer<T> a_, b_;
  AlignedBuffer<float> packed_;             // float only: all layers' packed kernels
  std::vector<std::size_t> packed_offset_;  // per layer (hidden layers, then the output layer)
  // float only, IntegrateEuler's LayerNorm folding: per layer l >= 1 (hidden layers 1.., then the
  // output layer) c1 = gamma_{l-1} W_l and c2 = beta_{l-1} W_l + b_l at fold_offset_[l - 1], then
  // gamma_L * w_out (the output dot's weights, for a scalar output).
  AlignedBuffer<float> fold_;
  std::vector<std::size_t> fold_offset_;
  // float, kStrassen where it applies: the seven packed B combinations of every hidden layer l >=
  // 1's (LayerNorm-scaled) kernel, layer after layer, and StrassenPackB's scratch.
  bool strassen_ = false;
  AlignedBuffer<float> strassen_forms_, strassen_scratch_;
  // kBf16Inference only: layers 1.. and the output layer's kernels in the bf16 GEMM's packed form
  // (gemm_bf16.h) at packed16_offset_[l - 1] (Infer: W as it is; IntegrateEuler: diag(gamma) W
  // after a LayerNorm), packed by PackForInference or IntegrateEuler like the float forms.
  MatmulPrecision precision_ = MatmulPrecision::kFp32;
  AlignedBuffer<Bf16> packed16_;
  std::vector<std::size_t> packed16_offset_;
};

template <typename T>
class Mlp {
 public:
  Mlp(MlpSpec spec, std::uint64_t seed);

  const MlpSpec& spec() const { return spec_; }

  // The flat parameter and gradient buffers (same layout; see ParamSet).
  std::span<T> params() { return params_.values(); }
  std::span<const T> params() const { return params_.values(); }
  std::span<T> grads() { return params_.grads(); }
  std::span<const T> grads() const { return params_.grads(); }
  ParamSet<T>& param_set() { return params_; }
  const ParamSet<T>& param_set() const { return params_; }
  void ZeroGrad() { params_.ZeroGrad(); }

  MlpWorkspace<T> MakeWorkspace(int max_rows) const;
  // precision: see InferenceWorkspace (double always runs kFp32).
  InferenceWorkspace<T> MakeInferenceWorkspace(
      int max_rows, MatmulAlgorithm algorithm = MatmulAlgorithm::kClassic,
      MatmulPrecision precision = MatmulPrecision::kFp32) const;

  // Training forward of x (rows x input_dim, rows <= ws.max_rows()). Returns ws.output().
  // float, rows > 4: fused like Infer (row blocks through every layer while in L2, the caches
  // written as each block passes), with the same arithmetic, so the two agree bitwise.
  const T* Forward(const T* x, int rows, MlpWorkspace<T>& ws) const;

  // Backward of the last Forward on ws, given dy = dLoss/dOutput (rows x output_dim). Accumulates
  // (+=) the parameter gradients unless mode is kInputOnly; writes dx = dLoss/dx (rows x
  // input_dim) when dx is not null. Overwrites the workspace's gradient buffers, not its caches.
  // float, rows >= kFusedBackwardRows: fused per layer, each row block's input-gradient product
  // followed at once by the layer's GELU / LayerNorm backward while the block is in L2, the
  // blocks spread over threads without barriers (fused_blocks.h); the weight gradients stay
  // whole-batch products. Bitwise identical for any thread count, equal to the layered path to
  // rounding (the bias and LayerNorm sums go by other blocks).
  void Backward(const T* dy, MlpWorkspace<T>& ws, T* dx, GradMode mode = GradMode::kAccumulate);

  // Inference forward: y (rows x output_dim) for x, no caches. Bitwise equal to Forward for the
  // same rows. float, rows > 4: fused row blocks, each taken through every layer while it is in
  // L2 (GEMM, GELU, LayerNorm), the blocks spread over OpenMP threads; the kernels are packed into
  // ws first.
  void Infer(const T* x, int rows, T* y, InferenceWorkspace<T>& ws) const;

  // Infer split in two, for many calls with unchanged parameters (batches through a frozen net):
  // pack the kernels into ws once, then InferPacked any number of times (IntegrateEuler packs forms
  // of its own into the same workspace: pack again after it). InferPacked after the parameters
  // changed would use the old ones: pack again after every update.
  void PackForInference(InferenceWorkspace<T>& ws) const;
  void InferPacked(const T* x, int rows, T* y, InferenceWorkspace<T>& ws) const;

  // Euler integration of the flow dx/dt = v(c, x, t) this network computes from input rows
  // [c | x | t] (output_dim = x_dim, input_dim = cond_dim + x_dim + 1): x (rows x x_dim) from
  // t = 0 to 1 in `steps` steps, in place. `input` holds the rows with their c columns filled.
  // float: `input` is only read and `velocity` unused; each row block goes through all the steps
  // while it stays in L2, and the conditioning's share of the first layer, c W_c + b, is computed
  // once per block instead of once per step (the rows change only in x and t), so it agrees with
  // step-by-step Infer to rounding, not bitwise. A workspace made with kStrassen, where
  // StrassenEulerApplies, multiplies the hidden layers by one Strassen level
  // (mlp_euler_strassen.cc; blocks cut independently of the thread count, so the bits still are).
  // double: step by step through Infer, writing the x and t columns of `input` and the field into
  // `velocity`.
  void IntegrateEuler(T* input, T* x, int rows, int steps, T* velocity,
                      InferenceWorkspace<T>& ws) const;

  // Multiply-add count of one forward row (2x this is its FLOPs).
  double MacsPerRow() const;

  // Views for tests and checkpoints: layer l's kernel / bias / LayerNorm scale and bias.
  const Linear<T>& hidden_linear(int l) const { return hidden_[l].linear; }
  const Linear<T>& output_linear() const { return output_; }
  std::size_t ln_scale_offset(int l) const { return hidden_[l].gamma; }
  std::size_t ln_bias_offset(int l) const { return hidden_[l].beta; }

 private:
  struct Hidden {
    Linear<T> linear;
    std::size_t gamma = 0;  // LayerNorm scale offset (LayerNorm only)
    std::size_t beta = 0;   // LayerNorm bias offset (LayerNorm only)
  };

  void InferLayered(const T* x, int rows, T* y, InferenceWorkspace<T>& ws) const;
  // Every layer's kernel in Sgemm's packed form at packed + offsets[l] (float only); the offsets
  // (and the size needed, returned) from PackedLayout.
  std::size_t PackedLayout(std::vector<std::size_t>* offsets) const;
  void PackKernels(float* packed, const std::vector<std::size_t>& offsets) const;
  void ForwardFused(const float* x, int rows, MlpWorkspace<T>& ws) const;
  // The transposed kernels W^T in packed form, for the fused backward (layer 0's only with_first).
  std::size_t TransposedLayout(std::vector<std::size_t>* offsets) const;
  void PackTransposedKernels(float* packed, const std::vector<std::size_t>& offsets,
                             bool with_first) const;
  void BackwardFused(const float* dy, MlpWorkspace<T>& ws, float* dx, bool accumulate);
  void SplitWeightGrad(const Linear<T>& lin, const float* x, const float* dz, int rows,
                       MlpWorkspace<T>& ws);
  // Both backward paths' element-wise part of hidden layer l, for rows [begin, end) of grad
  // (dL/dh in, dL/dz out; row stride = the layer's width): LayerNorm's and GELU's backward, and
  // when accumulating the rows' sums into part = [db | dgamma | dbeta] (max_width apart).
  // AddHiddenPartials adds `blocks` such partial rows, in order, into the layer's gradients.
  void HiddenBackwardRows(int l, const MlpWorkspace<T>& ws, int begin, int end, T* grad, T* part,
                          bool accumulate) const;
  void AddHiddenPartials(int l, const T* partials, int blocks);
  void InferFused(const float* x, int rows, float* y, InferenceWorkspace<T>& ws) const;
  // IntegrateEuler's Strassen path (mlp_euler_strassen.cc), after IntegrateEuler packed the first
  // layer's conditioning kernel and the LayerNorm folds into ws.
  void IntegrateEulerStrassen(const float* input, float* x, int rows, int steps,
                              InferenceWorkspace<T>& ws) const;
  // The fused path's pieces, for one row block of n rows on the calling thread: GELU (and
  // LayerNorm) of hidden layer l in place; layers first.. and the output layer from `in`.
  void FusedTail(int l, float* h, int n) const;
  void FusedFrom(int first, const float* in, int ld, int n, float* y,
                 const InferenceWorkspace<T>& ws) const;
  // Infer on a kBf16Inference workspace (any row count): the first layer in float, the others on
  // the bf16 GEMM from the element-wise passes' bf16 outputs (mlp_bf16.cc).
  void InferBf16(const float* x, int rows, float* y, InferenceWorkspace<T>& ws) const;
  void PackBf16Kernels(InferenceWorkspace<T>& ws) const;
  // IntegrateEuler's bf16 path, after IntegrateEuler packed the first layer's conditioning kernel
  // and the LayerNorm folds' c2 and output dot into ws (mlp_euler.cc).
  void IntegrateEulerBf16(const float* input, float* x, int rows, int steps,
                          InferenceWorkspace<T>& ws) const;

  MlpSpec spec_;
  ParamSet<T> params_;
  std::vector<Hidden> hidden_;
  Linear<T> output_;
};

extern template class Mlp<float>;
extern template class Mlp<double>;

}  // namespace dfc::nn
