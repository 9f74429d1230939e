// Mlp's bf16 inference paths (mlp.h's InferenceWorkspace precision, mlp_bf16.cc,
// mlp_euler_bf16.cc): the Euler ODE of a flow field the test trains, against float32, in the
// critic's shape (LayerNorm, scalar output: the folded LayerNorm) and the BC flow's (no LayerNorm,
// x_dim > 1); the folded path against a double reference of what it promises (LayerNorm of the
// rounded activations, c1 from the rounded kernel); Infer against float32 for few and many rows;
// bitwise 1 vs 2 threads; the fallback to fp32; no allocation in steady state. Every test runs the
// bf16 GEMM through the portable emulation (SetBf16Emulation), so no CPU skips them, and once more
// on the native kernel where this CPU's active set has one.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "common/nn/adam.h"
#include "common/nn/gelu.h"
#include "common/nn/gemm_bf16.h"
#include "common/nn/matmul_precision.h"
#include "common/nn/mlp.h"
#include "common/rng.h"
#include "tests/support/alloc_counter.h"
#include "tests/support/isa_test.h"

namespace dfc::nn {
namespace {

std::vector<float> RandomVector(std::uint64_t seed, std::size_t n, double scale = 1.0) {
  Rng rng(seed);
  std::vector<float> v(n);
  for (auto& x : v) x = static_cast<float>(scale * rng.Normal());
  return v;
}

// Sets the emulation for the scope's life, then restores it off.
class ScopedEmulation {
 public:
  explicit ScopedEmulation(bool on) { SetBf16Emulation(on); }
  ~ScopedEmulation() { SetBf16Emulation(false); }
};

// The bf16 GEMMs the tests run: the emulation always, the native kernel where the active set has
// one (the emulation off and bf16 still available).
std::vector<bool> EmulationModes() {
  std::vector<bool> modes = {true};
  SetBf16Emulation(false);
  if (Bf16Available()) modes.push_back(false);
  return modes;
}

struct ThreadsGuard {
  int saved = omp_get_max_threads();
  ~ThreadsGuard() { omp_set_num_threads(saved); }
};

// Flow matching on a small conditional distribution: c ~ N(0, I), x | c a two-component mixture
// per dimension, means +-(0.8 + 0.3 sin(c_d)) + 0.4 c_{d+1}, std 0.15: a bimodal target whose
// flow has real curvature. x0 ~ N(0, 1), t ~ U[0, 1), x_t = (1 - t) x0 + t x1, target x1 - x0.
// Adam (lr 1e-3), batch 256, `steps` steps, seed fixed.
void TrainFlow(Mlp<float>& field, int cond_dim, int x_dim, int steps, std::uint64_t seed) {
  const int w = field.spec().input_dim, batch = 256;
  Adam<float> adam(field.params().size(), {.learning_rate = 1e-3});
  auto ws = field.MakeWorkspace(batch);
  std::vector<float> in(batch * w), target(batch * x_dim), dy(batch * x_dim);
  Rng rng(seed);
  for (int s = 0; s < steps; ++s) {
    for (int i = 0; i < batch; ++i) {
      float* row = in.data() + i * w;
      for (int d = 0; d < cond_dim; ++d) row[d] = static_cast<float>(rng.Normal());
      const double t = rng.UniformDouble();
      for (int d = 0; d < x_dim; ++d) {
        const double sign = rng.UniformDouble() < 0.5 ? -1.0 : 1.0;
        const double mu =
            sign * (0.8 + 0.3 * std::sin(row[d % cond_dim])) + 0.4 * row[(d + 1) % cond_dim];
        const double x1 = mu + 0.15 * rng.Normal(), x0 = rng.Normal();
        row[cond_dim + d] = static_cast<float>((1 - t) * x0 + t * x1);
        target[i * x_dim + d] = static_cast<float>(x1 - x0);
      }
      row[cond_dim + x_dim] = static_cast<float>(t);
    }
    const float* pred = field.Forward(in.data(), batch, ws);
    for (int i = 0; i < batch * x_dim; ++i) dy[i] = 2.0f * (pred[i] - target[i]) / batch;
    field.ZeroGrad();
    field.Backward(dy.data(), ws, nullptr);
    adam.Step(field.params(), field.grads());
  }
}

// Rows [c | x | t] with c ~ N(0, I) and x0 ~ N(0, 1): the Bellman samples' inputs.
struct OdeRows {
  std::vector<float> input, x0;
};
OdeRows MakeRows(int rows, int cond_dim, int x_dim, std::uint64_t seed) {
  const int w = cond_dim + x_dim + 1;
  OdeRows out{std::vector<float>(rows * w, 0.0f), RandomVector(seed + 1, rows * x_dim)};
  const auto c = RandomVector(seed, rows * cond_dim);
  for (int r = 0; r < rows; ++r) {
    for (int d = 0; d < cond_dim; ++d) out.input[r * w + d] = c[r * cond_dim + d];
  }
  return out;
}

// The median and 99th percentile of |z_bf16 - z_fp32| / std(z_fp32), per output dimension pooled.
struct ErrorQuantiles {
  double median = 0, p99 = 0, max = 0;
};
ErrorQuantiles RelativeErrors(const std::vector<float>& ref, const std::vector<float>& got,
                              int x_dim) {
  const int rows = static_cast<int>(ref.size()) / x_dim;
  std::vector<double> rel;
  for (int d = 0; d < x_dim; ++d) {
    double sum = 0, sq = 0;
    for (int r = 0; r < rows; ++r) sum += ref[r * x_dim + d];
    const double mean = sum / rows;
    for (int r = 0; r < rows; ++r) sq += (ref[r * x_dim + d] - mean) * (ref[r * x_dim + d] - mean);
    const double sd = std::sqrt(sq / (rows - 1));
    for (int r = 0; r < rows; ++r) {
      rel.push_back(std::abs(double(got[r * x_dim + d]) - ref[r * x_dim + d]) / sd);
    }
  }
  std::sort(rel.begin(), rel.end());
  return {rel[rel.size() / 2], rel[static_cast<std::size_t>(0.99 * (rel.size() - 1))], rel.back()};
}

struct OdeCase {
  const char* name;
  int cond_dim, x_dim;
  std::vector<int> hidden;
  bool layer_norm;
  double median_bound, p99_bound;
};

// The Euler ODE (K = 10) in bf16 against float32 on a trained field, 4,000 rows. Bounds: the
// values measured (emulation, seeds as here; docs/performance.md, "bf16 inference") times about 3.
// Critic [128]x4 LN scalar: median 9.8e-4, p99 9.3e-3 (max 6.1e-2). BC flow [128]x3 x_dim 4:
// median 6.1e-4, p99 2.5e-3 (max 4.9e-3).
TEST(MlpBf16Test, EulerOdeOnATrainedFieldStaysCloseToFloat32) {
  const std::vector<OdeCase> cases = {
      {"critic [128]x4 LN, scalar", 12, 1, {128, 128, 128, 128}, true, 3e-3, 2.5e-2},
      {"bc flow [128]x3, x_dim 4", 10, 4, {128, 128, 128}, false, 2e-3, 7.5e-3},
  };
  for (const OdeCase& c : cases) {
    const MlpSpec spec{.input_dim = c.cond_dim + c.x_dim + 1,
                       .hidden = c.hidden,
                       .output_dim = c.x_dim,
                       .layer_norm = c.layer_norm};
    Mlp<float> field(spec, 7);
    TrainFlow(field, c.cond_dim, c.x_dim, 300, 8);
    const int rows = 4000, steps = 10;
    const OdeRows data = MakeRows(rows, c.cond_dim, c.x_dim, 9);
    std::vector<float> ref = data.x0, scratch(rows * c.x_dim);
    auto ws32 = field.MakeInferenceWorkspace(rows);
    field.IntegrateEuler(const_cast<float*>(data.input.data()), ref.data(), rows, steps,
                         scratch.data(), ws32);
    for (const bool emulated : EmulationModes()) {
      ScopedEmulation scoped(emulated);
      auto ws = field.MakeInferenceWorkspace(rows, MatmulAlgorithm::kClassic,
                                             MatmulPrecision::kBf16Inference);
      ASSERT_EQ(ws.precision(), MatmulPrecision::kBf16Inference);
      std::vector<float> got = data.x0;
      field.IntegrateEuler(const_cast<float*>(data.input.data()), got.data(), rows, steps,
                           scratch.data(), ws);
      const ErrorQuantiles e = RelativeErrors(ref, got, c.x_dim);
      std::printf("%s (%s): |dz|/std(z) median %.3g, p99 %.3g, max %.3g\n", c.name,
                  emulated ? "emulated" : Bf16KernelName().c_str(), e.median, e.p99, e.max);
      EXPECT_LT(e.median, c.median_bound) << c.name;
      EXPECT_LT(e.p99, c.p99_bound) << c.name;
      EXPECT_GT(e.median, 0.0) << c.name << ": the bf16 path ran the float kernels";
    }
  }
}

double GeluD(double x) {
  return 0.5 * x * (1.0 + std::tanh(std::sqrt(2.0 / M_PI) * (x + 0.044715 * x * x * x)));
}

// One velocity of the bf16 path's promise, in double: first layer from the float input; each
// later layer's pre-activation sum_p LN(bf16(g))_p bf16(gamma_p W_pj) + (beta W + b)_j, i.e.
// rstd (bf16(g) . bf16(gamma W)_j - mean sum_p bf16(gamma W)_pj) + c2_j, with mean and rstd of the
// rounded g; the scalar output a float dot of the unrounded g with gamma w.
double FoldedVelocity(const Mlp<float>& field, const float* row) {
  const MlpSpec& spec = field.spec();
  const auto p = field.params();
  const int layers = static_cast<int>(spec.hidden.size());
  std::vector<double> g;
  double mean = 0, rstd = 0;
  for (int l = 0; l < layers; ++l) {
    const Linear<float>& lin = field.hidden_linear(l);
    std::vector<double> z(lin.out);
    for (int j = 0; j < lin.out; ++j) {
      double s = p[lin.b + j];
      if (l == 0) {
        for (int q = 0; q < lin.in; ++q) s += double(row[q]) * p[lin.w + q * lin.out + j];
      } else {
        const std::size_t gamma = field.ln_scale_offset(l - 1), beta = field.ln_bias_offset(l - 1);
        double dot = 0, colsum = 0;
        for (int q = 0; q < lin.in; ++q) {
          const double k = RoundBf16(p[gamma + q] * p[lin.w + q * lin.out + j]);
          dot += RoundBf16(static_cast<float>(g[q])) * k;
          colsum += k;
          s += double(p[beta + q]) * p[lin.w + q * lin.out + j];
        }
        s += rstd * (dot - mean * colsum);
      }
      z[j] = s;
    }
    g.resize(lin.out);
    double sum = 0, sq = 0;
    const bool last = l == layers - 1;
    for (int j = 0; j < lin.out; ++j) {
      g[j] = GeluD(z[j]);
      const double r = last ? g[j] : RoundBf16(static_cast<float>(g[j]));
      sum += r;
      sq += r * r;
    }
    mean = sum / lin.out;
    rstd = 1.0 / std::sqrt(std::max(0.0, sq / lin.out - mean * mean) + 1e-6);
  }
  const Linear<float>& out = field.output_linear();
  const std::size_t gamma = field.ln_scale_offset(layers - 1),
                    beta = field.ln_bias_offset(layers - 1);
  double v = p[out.b];
  for (int q = 0; q < out.in; ++q) {
    v += ((g[q] - mean) * rstd * p[gamma + q] + p[beta + q]) * p[out.w + q];
  }
  return v;
}

// The folded bf16 Euler path against FoldedVelocity step by step, in double: it matches to float
// rounding (measured max |dx| 4.2e-7; an activation whose float GELU and the double one round to
// different bf16 values would move x by ~1e-5), bound 2e-5, where c1 from the unrounded kernel or
// LayerNorm's statistics of the unrounded g move x by far more (measured in the bf16 work's
// mutations, docs/performance.md, "bf16 inference").
// A first-layer bias of 1.5 gives the GELU outputs a mean of ~1.5 std, so that mean * c1 matters.
TEST(MlpBf16Test, FoldedEulerIsLayerNormOfTheRoundedActivations) {
  const int cond_dim = 5, rows = 64, steps = 4;
  const MlpSpec spec{
      .input_dim = cond_dim + 2, .hidden = {64, 64, 64}, .output_dim = 1, .layer_norm = true};
  Mlp<float> field(spec, 21);
  auto p = field.params();
  Rng rng(22);
  for (int l = 0; l < 3; ++l) {
    for (int j = 0; j < 64; ++j) {
      p[field.hidden_linear(l).b + j] = l == 0 ? 1.5f : static_cast<float>(0.2 * rng.Normal());
      p[field.ln_scale_offset(l) + j] = static_cast<float>(1.0 + 0.3 * rng.Normal());
      p[field.ln_bias_offset(l) + j] = static_cast<float>(0.2 * rng.Normal());
    }
  }
  OdeRows data = MakeRows(rows, cond_dim, 1, 23);
  std::vector<float> ref = data.x0;
  std::vector<float> row_in = data.input;
  for (int k = 0; k < steps; ++k) {
    for (int r = 0; r < rows; ++r) {
      float* row = row_in.data() + r * spec.input_dim;
      row[cond_dim] = ref[r];
      row[cond_dim + 1] = static_cast<float>(k) / steps;
      ref[r] = static_cast<float>(ref[r] + FoldedVelocity(field, row) / steps);
    }
  }
  for (const bool emulated : EmulationModes()) {
    ScopedEmulation scoped(emulated);
    auto ws = field.MakeInferenceWorkspace(rows, MatmulAlgorithm::kClassic,
                                           MatmulPrecision::kBf16Inference);
    std::vector<float> got = data.x0, scratch(rows);
    field.IntegrateEuler(data.input.data(), got.data(), rows, steps, scratch.data(), ws);
    double max_err = 0;
    for (int r = 0; r < rows; ++r) max_err = std::max(max_err, double(std::abs(got[r] - ref[r])));
    std::printf("folded bf16 Euler (%s) against its double reference: max |dx| %.3g\n",
                emulated ? "emulated" : Bf16KernelName().c_str(), max_err);
    EXPECT_LT(max_err, 2e-5);
  }
}

// Infer in bf16 against float32, few rows (the packed kernel's edge tiles: an actor's one row) and
// many (the fused blocks), with and without LayerNorm, an odd hidden width (the zero pad column);
// InferPacked after PackForInference equals Infer bitwise. Bound: |dy| <= 2e-2 (1 + |y|) for
// random Glorot weights and N(0, 1) inputs (measured max ~4e-3 here).
TEST(MlpBf16Test, InferMatchesFloat32AndInferPackedEqualsInfer) {
  for (const bool ln : {false, true}) {
    const MlpSpec spec{.input_dim = 17, .hidden = {64, 45, 64}, .output_dim = 6, .layer_norm = ln};
    Mlp<float> mlp(spec, 31);
    const int max_rows = 200;
    const auto x = RandomVector(32, max_rows * 17);
    auto ws32 = mlp.MakeInferenceWorkspace(max_rows);
    for (const bool emulated : EmulationModes()) {
      ScopedEmulation scoped(emulated);
      auto ws = mlp.MakeInferenceWorkspace(max_rows, MatmulAlgorithm::kClassic,
                                           MatmulPrecision::kBf16Inference);
      for (const int rows : {1, 3, 5, 200}) {
        std::vector<float> ref(rows * 6), got(rows * 6), packed(rows * 6);
        mlp.Infer(x.data(), rows, ref.data(), ws32);
        mlp.Infer(x.data(), rows, got.data(), ws);
        double max_err = 0;
        bool differs = false;
        for (int i = 0; i < rows * 6; ++i) {
          ASSERT_NEAR(got[i], ref[i], 2e-2 * (1 + std::abs(ref[i])))
              << "ln " << ln << " rows " << rows << " at " << i;
          max_err = std::max(max_err, double(std::abs(got[i] - ref[i])));
          differs |= got[i] != ref[i];
        }
        EXPECT_TRUE(differs) << "rows " << rows << ": the bf16 path gave the float bits";
        mlp.PackForInference(ws);
        mlp.InferPacked(x.data(), rows, packed.data(), ws);
        EXPECT_TRUE(packed == got) << "ln " << ln << " rows " << rows;
      }
    }
  }
}

// Bitwise the same bits on 1 and 2 threads, in the bf16 path: the Euler ODE (critic shape and
// BC shape) and Infer, for row counts with a ragged last block.
TEST(MlpBf16Test, BitwiseIdenticalForOneAndTwoThreads) {
  ThreadsGuard guard;
  for (const bool ln : {true, false}) {
    const int cond_dim = 20, x_dim = ln ? 1 : 3;
    const MlpSpec spec{.input_dim = cond_dim + x_dim + 1,
                       .hidden = {96, 96, 96},
                       .output_dim = x_dim,
                       .layer_norm = ln};
    Mlp<float> field(spec, 41);
    const int rows = 1501;
    const OdeRows data = MakeRows(rows, cond_dim, x_dim, 42);
    for (const bool emulated : EmulationModes()) {
      ScopedEmulation scoped(emulated);
      auto ws = field.MakeInferenceWorkspace(rows, MatmulAlgorithm::kClassic,
                                             MatmulPrecision::kBf16Inference);
      std::vector<std::vector<float>> euler, infer;
      for (const int threads : {1, 2}) {
        omp_set_num_threads(threads);
        std::vector<float> x = data.x0, scratch(rows * x_dim), y(rows * x_dim);
        field.IntegrateEuler(const_cast<float*>(data.input.data()), x.data(), rows, 10,
                             scratch.data(), ws);
        field.Infer(data.input.data(), rows, y.data(), ws);
        euler.push_back(x);
        infer.push_back(y);
      }
      EXPECT_TRUE(euler[0] == euler[1]) << "Euler, ln " << ln;
      EXPECT_TRUE(infer[0] == infer[1]) << "Infer, ln " << ln;
    }
  }
}

class MlpBf16FallbackTest : public testing::IsaTest {};
DFC_ISA_TEST_SUITE(MlpBf16FallbackTest);

// Where the active set has no bf16 dot products (and no emulation), a bf16 request gives a
// workspace that says kFp32 and runs the float path bit for bit: Infer (few and many rows) and
// the Euler ODE (the Strassen choice kept, as fp32 would).
TEST_P(MlpBf16FallbackTest, UnavailableBf16RunsTheFloat32PathBitwise) {
  SetBf16Emulation(false);
  if (Bf16Available()) GTEST_SKIP() << KernelIsaName(isa()) << " has bf16 dot products";
  const MlpSpec spec{
      .input_dim = 41, .hidden = {256, 256, 256}, .output_dim = 1, .layer_norm = true};
  Mlp<float> field(spec, 51);
  const int rows = 300;
  const OdeRows data = MakeRows(rows, 39, 1, 52);
  for (const MatmulAlgorithm algorithm : {MatmulAlgorithm::kClassic, MatmulAlgorithm::kStrassen}) {
    auto ws32 = field.MakeInferenceWorkspace(rows, algorithm);
    auto ws = field.MakeInferenceWorkspace(rows, algorithm, MatmulPrecision::kBf16Inference);
    EXPECT_EQ(ws.precision(), MatmulPrecision::kFp32);
    std::vector<float> a = data.x0, b = data.x0, scratch(rows);
    field.IntegrateEuler(const_cast<float*>(data.input.data()), a.data(), rows, 10, scratch.data(),
                         ws32);
    field.IntegrateEuler(const_cast<float*>(data.input.data()), b.data(), rows, 10, scratch.data(),
                         ws);
    EXPECT_TRUE(a == b);
    for (const int n : {1, rows}) {
      std::vector<float> ya(n), yb(n);
      field.Infer(data.input.data(), n, ya.data(), ws32);
      field.Infer(data.input.data(), n, yb.data(), ws);
      EXPECT_TRUE(ya == yb) << n << " rows";
    }
  }
}

// No heap allocation once warm: Infer of many rows and of one, and the Euler ODE, in bf16 on two
// threads, for batches no larger than the first.
TEST(MlpBf16Test, NoHeapAllocationInSteadyState) {
  ThreadsGuard guard;
  const MlpSpec spec{
      .input_dim = 39, .hidden = {128, 128, 128}, .output_dim = 1, .layer_norm = true};
  Mlp<float> field(spec, 61);
  const int rows = 600;
  const OdeRows data = MakeRows(rows, 37, 1, 62);
  for (const bool emulated : EmulationModes()) {
    ScopedEmulation scoped(emulated);
    auto ws = field.MakeInferenceWorkspace(rows, MatmulAlgorithm::kClassic,
                                           MatmulPrecision::kBf16Inference);
    std::vector<float> x = data.x0, scratch(rows), y(rows);
    omp_set_num_threads(2);
    auto step = [&](int r) {
      field.IntegrateEuler(const_cast<float*>(data.input.data()), x.data(), r, 10, scratch.data(),
                           ws);
      field.Infer(data.input.data(), r, y.data(), ws);
      field.Infer(data.input.data(), 1, y.data(), ws);
    };
    step(rows);  // warm-up: thread pool, per-thread buffers
    testing::ScopedAllocCounter counter;
    for (int i = 0; i < 3; ++i) step(rows - 50 * i);
    EXPECT_EQ(counter.count(), 0);
  }
}

}  // namespace
}  // namespace dfc::nn
