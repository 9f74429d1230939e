// agent.matmul_precision at the agent level (learner/config.proto, common/nn/matmul_precision.h):
// which of an agent's workspaces take the precision (the target critic's Bellman ODE and the BC
// flow's distillation target; never acting nor any pass that produces a gradient), and the
// end-to-end error of DFC's Bellman samples under bf16_inference against fp32 on a critic trained
// a few hundred steps. The bf16 path runs through the portable emulation
// (nn::SetBf16Emulation), so that these tests run on every CPU.
#include "common/nn/matmul_precision.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "common/nn/isa.h"
#include "common/nn/precision_notice.h"
#include "learner/agents/agent.h"
#include "learner/agents/dfc.h"
#include "learner/agents/fc.h"
#include "tests/learner/agents/agent_testing.h"

namespace dfc::learner {
namespace {

using namespace dfc::learner::testing;  // NOLINT: the shared agent-test helpers
using nn::MatmulPrecision;

// Turns the portable bf16 emulation on for a scope (workspaces made inside honour bf16 on any
// CPU), and off again.
class Bf16Emulation {
 public:
  Bf16Emulation() { nn::SetBf16Emulation(true); }
  ~Bf16Emulation() { nn::SetBf16Emulation(false); }
};

// Runs a scope on a kernel set without bf16 dot products (the widest this CPU has), so the
// fallback is tested on bf16 CPUs too; the set in use before comes back after.
class SetWithoutBf16 {
 public:
  SetWithoutBf16() : saved_(nn::ActiveIsa()) {
    nn::SetBf16Emulation(false);
    for (nn::KernelIsa isa : {nn::KernelIsa::kAvx512, nn::KernelIsa::kAvx2}) {
      if (nn::CpuHasIsa(isa)) {
        nn::SetActiveIsa(isa);
        return;
      }
    }
    nn::SetActiveIsa(nn::KernelIsa::kPortable);
  }
  ~SetWithoutBf16() { nn::SetActiveIsa(saved_); }

 private:
  nn::KernelIsa saved_;
};

AgentOptions WithPrecision(AgentOptions o, MatmulPrecision p) {
  o.matmul_precision = p;
  return o;
}

// Copies every checkpointed buffer, counter and the random stream of `from` into `to` (agents
// of the same options up to the precision): `to` is then `from` in another precision.
template <typename A>
void CopyAgent(A& from, A& to) {
  const auto src = from.State();
  const auto dst = to.State();
  ASSERT_EQ(src.size(), dst.size());
  for (std::size_t t = 0; t < src.size(); ++t) {
    ASSERT_EQ(src[t].size, dst[t].size) << src[t].name;
    std::memcpy(dst[t].data, src[t].data, sizeof(float) * src[t].size);
  }
  const auto cs = from.Counters();
  const auto cd = to.Counters();
  for (std::size_t c = 0; c < cs.size(); ++c) *cd[c].second = *cs[c].second;
  to.rng() = from.rng();
}

TEST(MatmulPrecisionAgentTest, OnlyTheGradientFreeTargetsTakeThePrecision) {
  const Bf16Emulation emulation;
  const AgentOptions fp32 = Small("dfc");
  const AgentOptions bf16 = WithPrecision(fp32, MatmulPrecision::kBf16Inference);
  DfcAgent<float> a(fp32), b(bf16);
  EXPECT_EQ(a.ode_precision(), MatmulPrecision::kFp32);
  EXPECT_EQ(a.actor().distill_precision(), MatmulPrecision::kFp32);
  EXPECT_EQ(b.ode_precision(), MatmulPrecision::kBf16Inference);
  EXPECT_EQ(b.actor().distill_precision(), MatmulPrecision::kBf16Inference);
  // Act gives the Bellman target's next actions: fp32 in both.
  EXPECT_EQ(b.actor().act_precision(), MatmulPrecision::kFp32);
  // The double agents (the finite-difference checks) never run bf16.
  DfcAgent<double> d(Tiny("dfc"));
  EXPECT_EQ(d.ode_precision(), MatmulPrecision::kFp32);
}

// Without bf16 on the kernel set (avx512 or avx2 forced, emulation off), a bf16_inference agent
// runs fp32: bit for bit the fp32 agent's steps.
TEST(MatmulPrecisionAgentTest, WithoutBf16TheRequestRunsFp32BitForBit) {
  const SetWithoutBf16 no_bf16;
  ASSERT_FALSE(nn::Bf16Available());
  const AgentOptions fp32 = Small("dfc");
  DfcAgent<float> a(fp32), b(WithPrecision(fp32, MatmulPrecision::kBf16Inference));
  EXPECT_EQ(b.ode_precision(), MatmulPrecision::kFp32);
  const Batch batch = RandomBatch(fp32, 4);
  StepMetrics ma, mb;
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(a.TrainStep(View(batch), ma).ok());
    ASSERT_TRUE(b.TrainStep(View(batch), mb).ok());
  }
  const auto sa = a.State(), sb = b.State();
  for (std::size_t t = 0; t < sa.size(); ++t) {
    EXPECT_EQ(std::memcmp(sa[t].data, sb[t].data, sizeof(float) * sa[t].size), 0) << sa[t].name;
  }
}

// FC's actor gradient goes through the online flow critic's K-step ODE (a pass that produces a
// gradient: fp32 always) and the BC flow loss; with alpha = 0 the distillation target (bf16)
// enters with weight 0. So the actor's gradients of a bf16_inference agent equal the fp32
// agent's bit for bit, although its Bellman samples differ.
TEST(MatmulPrecisionAgentTest, TheGradientPassesStayFp32) {
  const Bf16Emulation emulation;
  AgentOptions o = Small("fc");
  o.alpha = 0;
  FcAgent<float> a(o), b(WithPrecision(o, MatmulPrecision::kBf16Inference));
  const Batch batch = RandomBatch(o, 6);
  StepMetrics m;
  for (FcAgent<float>* agent : {&a, &b}) {
    agent->BellmanSamples(View(batch), m);
    agent->FlowCriticGradients(View(batch));
    agent->ActorGradients(View(batch), m);
  }
  for (auto get : {+[](FcAgent<float>& x) { return x.actor().one_step().grads(); },
                   +[](FcAgent<float>& x) { return x.actor().bc_flow().grads(); }}) {
    const auto ga = get(a), gb = get(b);
    ASSERT_EQ(ga.size(), gb.size());
    EXPECT_EQ(std::memcmp(ga.data(), gb.data(), sizeof(float) * ga.size()), 0);
  }
}

// The end-to-end check: a DFC critic trained 200 fp32 steps, then its Bellman samples
// z~ = r + gamma mask z'(K-step target ODE) in bf16_inference against fp32 from the same state
// and noise, through the portable emulation and, where the CPU has it, the native avx512_bf16
// set. With inputs rounded to bf16 (relative error <= 2^-8 each, gemm_bf16.h) the velocity field
// is off by well under 1 % of its size, and K = 4 Euler steps of dt = 1/4 add those up: the
// bounds below (median |dz| / std(z) < 0.25 %, 99th percentile < 1.5 %) leave a factor of 3 over
// the measured figures (median 0.091 %, p99 0.34 %, emulated and native alike; recorded as test
// properties); the lower bound on the median says the bf16 path really ran.
TEST(MatmulPrecisionAgentTest, DfcBellmanSamplesInBf16StayCloseToFp32) {
  omp_set_num_threads(2);
  AgentOptions o = Small("dfc");
  o.hidden = {64, 64};
  DfcAgent<float> fp32(o);
  StepMetrics m;
  m.reserve(16);
  for (int step = 0; step < 200; ++step) {
    const Batch batch = RandomBatch(o, 100 + step % 16);
    ASSERT_TRUE(fp32.TrainStep(View(batch), m).ok()) << step;
  }
  const Batch batch = RandomBatch(o, 999);
  const Rng rng = fp32.rng();
  fp32.BellmanSamples(View(batch), m);
  const int n = o.batch_size * o.num_return_samples;
  const std::vector<float> z(fp32.bellman_samples(), fp32.bellman_samples() + n);
  double mean = 0, var = 0;
  for (int i = 0; i < n; ++i) mean += z[i];
  mean /= n;
  for (int i = 0; i < n; ++i) var += (z[i] - mean) * (z[i] - mean);
  const double sd = std::sqrt(var / (n - 1));
  ASSERT_GT(sd, 0.1) << "a degenerate return distribution tests nothing";
  nn::SetBf16Emulation(false);
  const bool native = nn::Bf16Available();
  for (bool emulated : {true, false}) {
    if (!emulated && !native) continue;  // no avx512_bf16 here: the emulation stands for it
    nn::SetBf16Emulation(emulated);
    const std::string mode = emulated ? "emulated" : "native";
    DfcAgent<float> bf16(WithPrecision(o, MatmulPrecision::kBf16Inference));
    CopyAgent(fp32, bf16);
    bf16.rng() = rng;  // the state before fp32's BellmanSamples: the same draws
    ASSERT_EQ(bf16.ode_precision(), MatmulPrecision::kBf16Inference) << mode;
    bf16.BellmanSamples(View(batch), m);
    nn::SetBf16Emulation(false);
    const float* zb = bf16.bellman_samples();
    std::vector<double> err(n);
    for (int i = 0; i < n; ++i) err[i] = std::abs(static_cast<double>(zb[i]) - z[i]) / sd;
    std::sort(err.begin(), err.end());
    const double median = err[n / 2], p99 = err[(99 * n) / 100];
    RecordProperty("median_dz_over_std_" + mode, std::to_string(median));
    RecordProperty("p99_dz_over_std_" + mode, std::to_string(p99));
    std::printf("%s: median |dz|/std(z) %.3g, p99 %.3g (std(z) %.3g, %d samples)\n", mode.c_str(),
                median, p99, sd, n);
    EXPECT_GT(median, 1e-6) << mode << ": the Bellman samples equal fp32's: bf16 did not run";
    EXPECT_LT(median, 2.5e-3) << mode << ", p99 " << p99;
    EXPECT_LT(p99, 1.5e-2) << mode << ", median " << median;
  }
}

// The fallback line: only for a bf16 request the set cannot honour, naming the set and the fix,
// and only once per process however many networks ask.
TEST(PrecisionFallbackNotice, OncePerProcessForABf16RequestWithoutBf16) {
  const SetWithoutBf16 no_bf16;
  ASSERT_FALSE(nn::Bf16Available());
  EXPECT_FALSE(nn::TakePrecisionFallbackNotice(MatmulPrecision::kFp32).has_value());
  const auto first = nn::TakePrecisionFallbackNotice(MatmulPrecision::kBf16Inference);
  ASSERT_TRUE(first.has_value());
  EXPECT_NE(first->find(std::string("the kernel set ") + nn::KernelIsaName(nn::ActiveIsa()) +
                        " has no bf16 dot products"),
            std::string::npos)
      << *first;
  EXPECT_NE(first->find("run on a CPU with AVX512_BF16"), std::string::npos) << *first;
  EXPECT_FALSE(nn::TakePrecisionFallbackNotice(MatmulPrecision::kBf16Inference).has_value());
}

}  // namespace
}  // namespace dfc::learner
