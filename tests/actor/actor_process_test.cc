// ActorProcess over an InProcessBus: waits for weights, adopts only valid newer ones, collects
// only while the learner asks and the replay admits, stamps its batches, serves evaluation
// requests, pauses on stale weights and on control, and stops.
#include "actor/actor_process.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include "actor/gaussian_policy.h"
#include "actor/learned_policy.h"
#include "actor/one_step_policy.h"
#include "common/check.h"
#include "common/nn/matmul_precision.h"
#include "common/nn/mlp.h"
#include "common/rng.h"
#include "common/transport/in_process.h"

namespace dfc::actor {
namespace {

constexpr char kEnv[] = "pointmaze-medium-navigate-singletask-task1-v0";

transport::PolicyWeights Weights(std::int64_t version, std::size_t count) {
  transport::PolicyWeights w;
  w.version = version;
  w.obs_dim = 2;
  w.action_dim = 2;
  w.hidden = {16, 16};
  w.weights.assign(count, 0.01f);
  transport::Seal(w);
  return w;
}

transport::ProcessStatus Learner(bool collect) {
  transport::ProcessStatus s;
  s.role = "learner";
  s.state = "running";
  s.metrics = {{"collect", collect ? 1.0 : 0.0}};
  return s;
}

transport::ProcessStatus Replay(bool can_insert) {
  transport::ProcessStatus s;
  s.role = "replay";
  s.state = "running";
  s.metrics = {{"can_insert", can_insert ? 1.0 : 0.0}};
  return s;
}

// The flat parameter count of [s | eps] (2 + 2) -> hidden -> 2 (nn::ParamSet pads its blocks).
std::size_t Count(std::vector<int> hidden) {
  return OneStepPolicy(2, 2, {.input_dim = 4, .hidden = std::move(hidden), .output_dim = 2})
      .weight_count();
}

class ActorProcessTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ActorProcessOptions o;
    o.id = 3;
    o.incarnation = 2;
    o.env = kEnv;
    o.batch_rows = 8;
    o.exploration_noise = 0.3;
    o.stale_after_s = 0.3;
    o.status_every_s = 0;
    auto a = ActorProcess::Make(o, bus_);
    ASSERT_TRUE(a.ok()) << a.status().message();
    actor_ = std::move(a).value();
    weights_ = std::move(bus_.PolicyPublisher()).value();
    learner_ = std::move(bus_.StatusPublisher()).value();
    replay_ = std::move(bus_.StatusPublisher()).value();
    transitions_ = std::move(bus_.TransitionSubscriber()).value();
    control_ = std::move(bus_.ControlPublisher()).value();
    eval_ = std::move(bus_.EvalRequestPublisher()).value();
    results_ = std::move(bus_.EvalResultSubscriber()).value();
    count_ = Count({16, 16});
  }
  void Poll(int n) {
    for (int i = 0; i < n; ++i) ASSERT_TRUE(actor_->Poll(std::chrono::milliseconds(1)).ok());
  }
  std::vector<transport::TransitionBatch> Sent() {
    std::vector<transport::TransitionBatch> got;
    transitions_->Take(got, 1000);
    return got;
  }

  transport::InProcessBus bus_;
  std::unique_ptr<ActorProcess> actor_;
  std::unique_ptr<transport::Publisher<transport::PolicyWeights>> weights_;
  std::unique_ptr<transport::Publisher<transport::ProcessStatus>> learner_, replay_;
  std::unique_ptr<transport::Subscriber<transport::TransitionBatch>> transitions_;
  std::unique_ptr<transport::Publisher<transport::Control>> control_;
  std::unique_ptr<transport::Publisher<transport::EvalRequest>> eval_;
  std::unique_ptr<transport::Subscriber<transport::EvalResult>> results_;
  std::size_t count_ = 0;
};

TEST_F(ActorProcessTest, CollectsOnlyWithWeightsWhileTheLearnerAsksAndTheReplayAdmits) {
  Poll(3);
  EXPECT_EQ(actor_->state(), "waiting");
  ASSERT_TRUE(weights_->Write(Weights(100, count_)).ok());
  Poll(3);
  EXPECT_EQ(actor_->policy_version(), 100);
  EXPECT_EQ(actor_->state(), "idle");  // the learner is offline: nothing collected
  EXPECT_TRUE(Sent().empty());

  ASSERT_TRUE(learner_->Write(Learner(true)).ok());
  // The learner collects, but no replay has been heard: its insert budget is unknown, so the
  // actor waits rather than collect without limit.
  Poll(5);
  EXPECT_EQ(actor_->state(), "waiting");
  EXPECT_EQ(actor_->counters().env_steps, 0);
  ASSERT_TRUE(replay_->Write(Replay(true)).ok());
  Poll(40);
  EXPECT_EQ(actor_->state(), "running");
  std::vector<transport::TransitionBatch> sent = Sent();
  ASSERT_GE(sent.size(), 4u);
  for (std::size_t i = 0; i < sent.size(); ++i) {
    EXPECT_EQ(sent[i].seq, i);
    EXPECT_EQ(sent[i].actor_id, 3u);
    EXPECT_EQ(sent[i].incarnation, 2u);
    EXPECT_EQ(sent[i].policy_version, 100);
    EXPECT_TRUE(transport::Validate(sent[i], 2, 2).ok());
  }
  EXPECT_EQ(actor_->counters().env_steps, 40);  // one env step per tick once collecting

  ASSERT_TRUE(replay_->Write(Replay(false)).ok());
  Poll(20);
  EXPECT_EQ(actor_->state(), "throttled");
  Sent();  // the partial batch flushed when pausing
  const std::int64_t steps = actor_->counters().env_steps;
  Poll(20);
  EXPECT_EQ(actor_->counters().env_steps, steps);
  ASSERT_TRUE(replay_->Write(Replay(true)).ok());
  Poll(5);
  EXPECT_EQ(actor_->state(), "running");
}

// The switch to online: the learner's collect flag can reach the actor before the replay has seen
// the learner's first online request, while the replay's last status is still an offline one
// (online 0, no limit). The actor may not spend that: it waits for the replay's online budget, and
// then sends no more than its share of it (plus the rows of one batch).
TEST_F(ActorProcessTest, WaitsForTheOnlineReplaysBudgetAtTheSwitch) {
  ASSERT_TRUE(weights_->Write(Weights(100, count_)).ok());
  transport::ProcessStatus offline = Replay(true);
  offline.metrics.push_back({"online", 0.0});
  offline.metrics.push_back({"insert_budget", 1e9});
  ASSERT_TRUE(replay_->Write(offline).ok());
  ASSERT_TRUE(learner_->Write(Learner(true)).ok());
  Poll(30);
  EXPECT_EQ(actor_->state(), "throttled");
  EXPECT_EQ(actor_->counters().env_steps, 0);
  EXPECT_TRUE(Sent().empty());

  transport::ProcessStatus online = Replay(true);
  online.metrics.push_back({"online", 1.0});
  online.metrics.push_back({"insert_budget", 12.0});
  online.metrics.push_back({"actors", 1.0});
  ASSERT_TRUE(replay_->Write(online).ok());
  Poll(60);
  EXPECT_EQ(actor_->state(), "throttled");  // the 12 admitted rows are spent
  EXPECT_EQ(actor_->counters().env_steps, 12);
}

TEST_F(ActorProcessTest, RefusesBadWeightsAndKeepsActingWithTheOld) {
  ASSERT_TRUE(weights_->Write(Weights(10, count_)).ok());
  Poll(2);
  ASSERT_EQ(actor_->policy_version(), 10);
  transport::PolicyWeights corrupt = Weights(11, count_);
  corrupt.weights[3] = 5.0f;  // after sealing
  ASSERT_TRUE(weights_->Write(corrupt).ok());
  Poll(2);
  transport::PolicyWeights dims = Weights(12, count_);
  dims.obs_dim = 29;
  transport::Seal(dims);
  ASSERT_TRUE(weights_->Write(dims).ok());
  Poll(2);
  transport::PolicyWeights nan = Weights(13, count_);
  nan.weights[0] = std::nanf("");
  transport::Seal(nan);
  ASSERT_TRUE(weights_->Write(nan).ok());
  Poll(2);
  transport::PolicyWeights short_w = Weights(14, count_ - 1);
  ASSERT_TRUE(weights_->Write(short_w).ok());
  Poll(2);
  EXPECT_EQ(actor_->policy_version(), 10);
  EXPECT_EQ(actor_->counters().weights_rejected, 4);
  ASSERT_TRUE(weights_->Write(Weights(9, count_)).ok());  // older than ours: ignored
  Poll(2);
  EXPECT_EQ(actor_->policy_version(), 10);
  // A different layout is a new network, built on the fly.
  transport::PolicyWeights wider = Weights(20, Count({32}));
  wider.hidden = {32};
  transport::Seal(wider);
  ASSERT_TRUE(weights_->Write(wider).ok());
  Poll(2);
  EXPECT_EQ(actor_->policy_version(), 20);
}

// SAC's weights name the Gaussian network: the actor builds it, samples its actions while
// collecting, and refuses a kind it does not know or a count that does not fit the kind.
TEST_F(ActorProcessTest, BuildsTheNetworkTheWeightsKindNames) {
  const std::size_t gaussian =
      GaussianPolicy(2, 2, {.input_dim = 2, .hidden = {16, 16}, .output_dim = 4}).weight_count();
  const std::int64_t none = actor_->policy_version();
  transport::PolicyWeights unknown = Weights(5, gaussian);
  unknown.kind = static_cast<PolicyKind>(7);
  transport::Seal(unknown);
  ASSERT_TRUE(weights_->Write(unknown).ok());
  Poll(2);
  EXPECT_EQ(actor_->policy_version(), none);
  transport::PolicyWeights wrong_count = Weights(6, gaussian + 16);
  wrong_count.kind = PolicyKind::kGaussian;
  transport::Seal(wrong_count);
  ASSERT_TRUE(weights_->Write(wrong_count).ok());
  Poll(2);
  EXPECT_EQ(actor_->policy_version(), none);
  EXPECT_EQ(actor_->counters().weights_rejected, 2);
  EXPECT_NE(actor_->counters().last_error.find("gaussian network"), std::string::npos)
      << actor_->counters().last_error;

  transport::PolicyWeights w = Weights(7, gaussian);
  w.kind = PolicyKind::kGaussian;
  transport::Seal(w);
  ASSERT_TRUE(weights_->Write(w).ok());
  ASSERT_TRUE(learner_->Write(Learner(true)).ok());
  ASSERT_TRUE(replay_->Write(Replay(true)).ok());
  Poll(20);
  EXPECT_EQ(actor_->policy_version(), 7);
  const auto sent = Sent();
  ASSERT_FALSE(sent.empty());
  // The same weights at every state: the spread of the actions is the Gaussian's own sampling
  // (a pre-tanh std near 1, against 0.3 for the one-step policy with this actor's noise).
  double lo = 1, hi = -1;
  for (const auto& b : sent) {
    for (float a : b.actions) {
      EXPECT_LE(std::abs(a), 1.0f);
      lo = std::min<double>(lo, a);
      hi = std::max<double>(hi, a);
    }
  }
  EXPECT_GT(hi - lo, 1.6) << "lo " << lo << " hi " << hi;
}

// --- Exploration noise: the learner's, carried by its weights, unless the actor is given one ---

// Weights of a one-step policy [s | eps] -> 16 (LayerNorm) -> 2 whose action depends on the state
// but not on eps (eps's rows of the first kernel are zero), so the policy's own action at a state
// can be recomputed exactly; the output kernel is scaled down so actions stay within about +-0.2,
// where noise of std 0.3 reaches the clip at +-1 only beyond 2.7 sigma (checked below).
transport::PolicyWeights StateOnlyWeights(std::int64_t version, double noise) {
  nn::Mlp<float> net(LearnedPolicySpec(PolicyKind::kOneStep, 2, 2, {16}, true), /*seed=*/11);
  const nn::Linear<float>& first = net.hidden_linear(0);
  for (int row = 2; row < 4; ++row) {  // the eps inputs
    for (int j = 0; j < first.out; ++j) net.params()[first.w + row * first.out + j] = 0.0f;
  }
  const nn::Linear<float>& out = net.output_linear();
  for (int i = 0; i < out.in * out.out; ++i) net.params()[out.w + i] *= 0.05f;
  transport::PolicyWeights w;
  w.version = version;
  w.obs_dim = 2;
  w.action_dim = 2;
  w.hidden = {16};
  w.layer_norm = true;
  w.exploration_noise = noise;
  w.weights.assign(net.params().begin(), net.params().end());
  transport::Seal(w);
  return w;
}

// The differences between the collected actions and the policy's own at the same states.
struct ActionDiffs {
  std::vector<double> diffs;
  double max_policy_action = 0;
  std::size_t rows = 0;
};

ActionDiffs Diffs(const std::vector<transport::TransitionBatch>& sent,
                  const transport::PolicyWeights& w,
                  nn::MatmulPrecision precision = nn::MatmulPrecision::kFp32) {
  auto policy = MakeLearnedPolicy(w.kind, 2, 2, w.hidden, w.layer_norm, precision);
  DFC_CHECK(policy->SetWeights(w.weights.data(), w.weights.size()).ok());
  Rng rng(123);  // the policy ignores eps: any draws give the same action
  ActionDiffs d;
  float a[2];
  for (const auto& b : sent) {
    for (int r = 0; r < b.rows; ++r) {
      policy->Act(&b.observations[2 * r], a, rng);
      for (int k = 0; k < 2; ++k) {
        d.diffs.push_back(static_cast<double>(b.actions[2 * r + k]) - a[k]);
        d.max_policy_action = std::max<double>(d.max_policy_action, std::abs(a[k]));
      }
      ++d.rows;
    }
  }
  return d;
}

double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

double Std(const std::vector<double>& v) {
  const double m = Mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

class ActorNoiseTest : public ActorProcessTest {
 protected:
  // A fresh actor with this noise option (< 0: the weights') and --matmul-precision (empty: the
  // weights'), its log lines kept.
  void Remake(double noise, const std::string& precision = "") {
    actor_.reset();
    ActorProcessOptions o;
    o.id = 4;
    o.env = kEnv;
    o.batch_rows = 8;
    o.seed = 9;
    o.status_every_s = 0;
    o.exploration_noise = noise;
    o.matmul_precision = precision;
    o.log = [this](const std::string& line) { log_.push_back(line); };
    auto a = ActorProcess::Make(o, bus_);
    ASSERT_TRUE(a.ok()) << a.status().message();
    actor_ = std::move(a).value();
  }
  // Collects `steps` env steps with `w` and returns what was sent.
  std::vector<transport::TransitionBatch> Collect(const transport::PolicyWeights& w, int steps) {
    EXPECT_TRUE(weights_->Write(w).ok());
    EXPECT_TRUE(learner_->Write(Learner(true)).ok());
    EXPECT_TRUE(replay_->Write(Replay(true)).ok());  // heard, and admitting
    std::vector<transport::TransitionBatch> sent;
    for (int i = 0; i < steps; i += 100) {
      Poll(std::min(100, steps - i));
      transitions_->Take(sent, 1000);
    }
    EXPECT_EQ(actor_->counters().env_steps, steps);
    return sent;
  }
  std::vector<std::string> log_;
};

TEST_F(ActorNoiseTest, WithFqlWeightsCollectsExactlyThePolicysActions) {
  Remake(-1);
  EXPECT_EQ(actor_->exploration_noise(), -1);
  const transport::PolicyWeights w = StateOnlyWeights(1, 0.0);  // fql: noise 0
  const ActionDiffs d = Diffs(Collect(w, 500), w);
  ASSERT_GE(d.rows, 490u);  // all but the last partial batch
  EXPECT_EQ(actor_->exploration_noise(), 0.0);
  for (std::size_t i = 0; i < d.diffs.size(); ++i) {
    ASSERT_EQ(d.diffs[i], 0.0) << "row " << i / 2 << " dim " << i % 2;
  }
  ASSERT_EQ(log_.size(), 1u);
  EXPECT_NE(log_[0].find("noise std 0 (from the learner's weights v1)"), std::string::npos)
      << log_[0];
}

// DFC's weights carry 0.3: the collected actions differ from the policy's by N(0, 0.3^2).
// 2000 steps x 2 dims: the std's standard error is 0.3 / sqrt(2 x 4000) = 0.0034 and the mean's
// 0.3 / sqrt(4000) = 0.0047; the tolerances are 0.015 and 0.02 (over 4 standard errors). The
// policy's actions stay within 0.25, so a clip at +-1 needs a 2.5-sigma draw: at most 0.6 % of
// the draws, which shrinks the std by well under 0.005.
TEST_F(ActorNoiseTest, WithDfcWeightsActionsDifferFromThePolicysWithStd03) {
  Remake(-1);
  const transport::PolicyWeights w = StateOnlyWeights(1, 0.3);
  const ActionDiffs d = Diffs(Collect(w, 2000), w);
  ASSERT_GE(d.rows, 1990u);
  ASSERT_LT(d.max_policy_action, 0.25);
  EXPECT_EQ(actor_->exploration_noise(), 0.3);
  EXPECT_NEAR(Std(d.diffs), 0.3, 0.015);
  EXPECT_NEAR(Mean(d.diffs), 0.0, 0.02);
  ASSERT_EQ(log_.size(), 1u);
  EXPECT_NE(log_[0].find("noise std 0.3 (from the learner's weights v1)"), std::string::npos)
      << log_[0];
}

// An explicit noise (dfc actor --noise) wins over the weights' value, and the log says so: 0.1
// against DFC weights' 0.3 (standard error of the std 0.1 / sqrt(2 x 2000) = 0.0016; tolerance
// 0.008), and 0 against them: exactly the policy's actions.
TEST_F(ActorNoiseTest, AnExplicitNoiseWinsOverTheWeightsAndTheLogSaysSo) {
  Remake(0.1);
  const transport::PolicyWeights w = StateOnlyWeights(1, 0.3);
  const ActionDiffs d = Diffs(Collect(w, 1000), w);
  ASSERT_GE(d.rows, 990u);
  EXPECT_EQ(actor_->exploration_noise(), 0.1);
  EXPECT_NEAR(Std(d.diffs), 0.1, 0.008);
  ASSERT_EQ(log_.size(), 1u);
  EXPECT_NE(log_[0].find("noise std 0.1 (--noise; the learner's weights v1 carry 0.3)"),
            std::string::npos)
      << log_[0];

  Remake(0.0);
  const ActionDiffs none = Diffs(Collect(StateOnlyWeights(2, 0.3), 300), w);
  ASSERT_GE(none.rows, 290u);
  for (double x : none.diffs) ASSERT_EQ(x, 0.0);
}

// No weights, no action, whatever the learner says; the log speaks once per carried value.
TEST_F(ActorNoiseTest, WaitsWithoutWeightsAndLogsEachNewCarriedNoise) {
  Remake(-1);
  ASSERT_TRUE(learner_->Write(Learner(true)).ok());
  Poll(20);
  EXPECT_EQ(actor_->state(), "waiting");
  EXPECT_EQ(actor_->counters().env_steps, 0);
  EXPECT_TRUE(log_.empty());
  ASSERT_TRUE(weights_->Write(StateOnlyWeights(1, 0.3)).ok());
  Poll(2);
  ASSERT_TRUE(weights_->Write(StateOnlyWeights(2, 0.3)).ok());  // the same noise: said already
  Poll(2);
  EXPECT_EQ(log_.size(), 1u);
  ASSERT_TRUE(weights_->Write(StateOnlyWeights(3, 0.0)).ok());
  Poll(2);
  EXPECT_EQ(actor_->policy_version(), 3);
  EXPECT_EQ(actor_->exploration_noise(), 0.0);
  ASSERT_EQ(log_.size(), 2u);
  EXPECT_NE(log_[1].find("noise std 0 (from the learner's weights v3)"), std::string::npos)
      << log_[1];
  // A noise that is not a std is refused with the weights (and the old ones kept).
  transport::PolicyWeights bad = StateOnlyWeights(4, -0.5);
  ASSERT_TRUE(weights_->Write(bad).ok());
  Poll(2);
  EXPECT_EQ(actor_->policy_version(), 3);
  EXPECT_NE(actor_->counters().last_error.find("exploration noise"), std::string::npos)
      << actor_->counters().last_error;
}

// --- Precision: the learner's agent.matmul_precision, carried by its weights, unless the actor is
// given one; a learner on another kernel set / precision is named in a warning ---

class ActorPrecisionTest : public ActorNoiseTest {
 protected:
  void SetUp() override {
    ActorNoiseTest::SetUp();
    nn::SetBf16Emulation(true);  // the bf16 path on any CPU
  }
  void TearDown() override { nn::SetBf16Emulation(false); }
  std::size_t Lines(const std::string& text) const {
    return static_cast<std::size_t>(std::count_if(log_.begin(), log_.end(), [&](const auto& l) {
      return l.find(text) != std::string::npos;
    }));
  }
};

// Weights carrying bf16_inference: the actor's actions are a bf16 policy's exactly (noise 0), not
// the fp32 policy's, and the log says so once; a learner describing another set gets a warning
// naming both, once per description.
TEST_F(ActorPrecisionTest, ActsInTheWeightsPrecisionAndWarnsAboutAnotherLearnerSet) {
  Remake(-1);
  transport::PolicyWeights w = StateOnlyWeights(1, 0.0);
  w.matmul_precision = static_cast<std::uint32_t>(nn::MatmulPrecision::kBf16Inference);
  w.learner_precision = "avx2 / fp32 (bf16_inference requested; avx2 has no bf16 dot products)";
  transport::Seal(w);
  const auto sent = Collect(w, 300);
  const ActionDiffs bf16 = Diffs(sent, w, nn::MatmulPrecision::kBf16Inference);
  ASSERT_GE(bf16.rows, 290u);
  for (double x : bf16.diffs) ASSERT_EQ(x, 0.0);
  const ActionDiffs fp32 = Diffs(sent, w);
  EXPECT_TRUE(std::any_of(fp32.diffs.begin(), fp32.diffs.end(), [](double x) { return x != 0; }))
      << "the actions equal the fp32 policy's: the forward did not run bf16";
  const std::string here = nn::DescribePrecision(nn::MatmulPrecision::kBf16Inference);
  EXPECT_EQ(actor_->precision(), here);
  EXPECT_EQ(Lines("acts (evaluations too) in " + here + " (from the learner's weights v1)"), 1u);
  EXPECT_EQ(Lines("warning: the learner runs avx2 / fp32"), 1u);
  EXPECT_EQ(Lines("this actor runs " + here), 1u);
  // Same learner again: said already. The learner on this actor's set: no warning.
  transport::PolicyWeights same = w;
  same.version = 2;
  transport::Seal(same);
  ASSERT_TRUE(weights_->Write(same).ok());
  Poll(2);
  same.version = 3;
  same.learner_precision = here;
  transport::Seal(same);
  ASSERT_TRUE(weights_->Write(same).ok());
  Poll(2);
  EXPECT_EQ(actor_->policy_version(), 3);
  EXPECT_EQ(Lines("warning:"), 1u);
}

// dfc actor --matmul-precision fp32 wins over bf16 weights: the fp32 policy's actions exactly; an
// unknown value is refused by Make.
TEST_F(ActorPrecisionTest, TheActorsFlagWinsAndAnUnknownValueIsRefused) {
  Remake(-1, "fp32");
  transport::PolicyWeights w = StateOnlyWeights(1, 0.0);
  w.matmul_precision = static_cast<std::uint32_t>(nn::MatmulPrecision::kBf16Inference);
  transport::Seal(w);
  const ActionDiffs d = Diffs(Collect(w, 200), w);
  ASSERT_GE(d.rows, 190u);
  for (double x : d.diffs) ASSERT_EQ(x, 0.0);
  EXPECT_EQ(Lines("(--matmul-precision; the learner's weights v1 carry bf16_inference)"), 1u);

  ActorProcessOptions o;
  o.env = kEnv;
  o.matmul_precision = "bf16";
  const auto bad = ActorProcess::Make(o, bus_);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("--matmul-precision bf16: must be fp32 or bf16_inference"),
            std::string::npos)
      << bad.status().message();
}

TEST_F(ActorProcessTest, ServesEvaluationRequestsWithTheRequestedVersion) {
  ASSERT_TRUE(weights_->Write(Weights(50, count_)).ok());
  ASSERT_TRUE(
      eval_->Write({.channel = 0, .request_id = 1, .min_policy_version = 60, .episodes = 2}).ok());
  Poll(3);
  std::vector<transport::EvalResult> got;
  EXPECT_EQ(results_->Take(got, 10), 0);  // our weights are older than asked: wait
  ASSERT_TRUE(weights_->Write(Weights(60, count_)).ok());
  Poll(3);
  ASSERT_EQ(results_->Take(got, 10), 1);
  EXPECT_EQ(got[0].actor_id, 3u);
  EXPECT_EQ(got[0].request_id, 1u);
  EXPECT_EQ(got[0].policy_version, 60);
  EXPECT_EQ(got[0].episodes, 2);
  EXPECT_EQ(got[0].length_sum, 2000.0);  // a near-zero policy never reaches the goal
  EXPECT_DOUBLE_EQ(got[0].return_sum, -2000.0);
  Poll(3);
  EXPECT_EQ(results_->Take(got, 10), 0);  // once per request
  EXPECT_TRUE(Sent().empty());            // evaluation writes no data
}

// A long evaluation keeps the actor's status flowing, marked "evaluating": the learner forgets an
// actor silent for 5 s, with the evaluation it owes (a manipulation evaluation runs far longer).
// The status topic keeps the last sample per process, so a reader samples it while the actor
// evaluates 20 episodes (20,000 steps) on another thread.
TEST_F(ActorProcessTest, PublishesItsStatusWhileEvaluating) {
  auto statuses = std::move(bus_.StatusSubscriber()).value();
  ASSERT_TRUE(weights_->Write(Weights(60, count_)).ok());
  Poll(2);
  ASSERT_TRUE(
      eval_->Write({.channel = 0, .request_id = 1, .min_policy_version = 60, .episodes = 20}).ok());
  std::atomic<bool> done{false};
  std::thread evaluator([&] {
    EXPECT_TRUE(actor_->Poll(std::chrono::milliseconds(1)).ok());
    done = true;
  });
  int evaluating = 0, seen = 0;
  std::vector<transport::ProcessStatus> got;
  while (!done) {
    got.clear();
    statuses->Take(got, 16);
    for (const auto& s : got) {
      ++seen;
      evaluating += s.role == "actor" && s.state == "evaluating";
    }
  }
  evaluator.join();
  std::vector<transport::EvalResult> results;
  ASSERT_EQ(results_->Take(results, 10), 1);
  EXPECT_EQ(results[0].episodes, 20);
  EXPECT_GT(evaluating, 0) << seen << " statuses read during the evaluation, none evaluating";
}

TEST_F(ActorProcessTest, PausesWhenTheLearnerFallsSilentAndStopsOnCommand) {
  ASSERT_TRUE(weights_->Write(Weights(5, count_)).ok());
  ASSERT_TRUE(learner_->Write(Learner(true)).ok());
  ASSERT_TRUE(replay_->Write(Replay(true)).ok());
  Poll(5);
  EXPECT_EQ(actor_->state(), "running");
  std::this_thread::sleep_for(std::chrono::milliseconds(400));  // > stale_after_s, no status
  Poll(2);
  EXPECT_EQ(actor_->state(), "stale");
  ASSERT_TRUE(learner_->Write(Learner(true)).ok());
  Poll(2);
  EXPECT_EQ(actor_->state(), "running");
  ASSERT_TRUE(
      control_->Write({.channel = 0, .generation = 1, .command = transport::Command::kPause}).ok());
  Poll(2);
  EXPECT_EQ(actor_->state(), "paused");
  ASSERT_TRUE(
      control_->Write({.channel = 0, .generation = 2, .command = transport::Command::kStop}).ok());
  auto more = actor_->Poll(std::chrono::milliseconds(1));
  ASSERT_TRUE(more.ok());
  EXPECT_FALSE(*more);
  EXPECT_EQ(actor_->state(), "stopped");
}

}  // namespace
}  // namespace dfc::actor
