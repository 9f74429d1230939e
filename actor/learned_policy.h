// LearnedPolicy: a Policy rebuilt from a learner's published weights, whatever agent trained it
// (common/policy_kind.h): OneStepPolicy for FQL's actor, GaussianPolicy for SAC's.
// MakeLearnedPolicy builds the network a weights message or a checkpoint describes, so that
// actors, `dfc eval` and `dfc train`'s evaluation never need to know the agent.
//
// Evaluation asks for the policy's deterministic action where it has one (SAC's mode, as FQL's
// and OGBench's evaluation with temperature 0); FQL's one-step policy has only its noise input,
// which evaluation samples as in FQL, so set_deterministic is a no-op there.
//
// Thread-safety: none per instance (see Policy).
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include "actor/policy.h"
#include "common/nn/mlp.h"
#include "common/policy_kind.h"
#include "common/status.h"

namespace dfc::actor {

class LearnedPolicy : public Policy {
 public:
  virtual PolicyKind kind() const = 0;
  virtual std::size_t weight_count() const = 0;
  virtual const nn::MlpSpec& spec() const = 0;
  // Replaces the weights (nn::Mlp's flat layout for spec()). Refuses a buffer of the wrong size
  // or with non-finite values, keeping the old weights.
  virtual Status SetWeights(const float* weights, std::size_t count) = 0;
  // The deterministic action from now on (evaluation) or the exploring one (collection).
  virtual void set_deterministic(bool /*deterministic*/) {}
  // The precision of the policy forward's products from now on (the run's matmul_precision: the
  // one-step policy honours bf16_inference where the kernel set has bf16; SAC's Gaussian stays
  // fp32, the bf16 passes being FQL / DFC's). Rebuilds the workspace when it changes: call
  // it between episodes, not per step.
  virtual void set_matmul_precision(nn::MatmulPrecision /*requested*/) {}
  // The precision the forward runs in (nn::EffectivePrecision of the request).
  virtual nn::MatmulPrecision matmul_precision() const { return nn::MatmulPrecision::kFp32; }
};

// The network of `kind` for these dims and hidden widths (input and output widths follow from
// the kind: common/policy_kind.h).
std::unique_ptr<LearnedPolicy> MakeLearnedPolicy(
    PolicyKind kind, int obs_dim, int action_dim, const std::vector<int>& hidden, bool layer_norm,
    nn::MatmulPrecision precision = nn::MatmulPrecision::kFp32);

// The network spec MakeLearnedPolicy builds.
nn::MlpSpec LearnedPolicySpec(PolicyKind kind, int obs_dim, int action_dim,
                              const std::vector<int>& hidden, bool layer_norm);

// Sets `policy` deterministic for the life of the guard (an evaluation inside a collecting
// actor), then back to exploring.
class DeterministicScope {
 public:
  explicit DeterministicScope(LearnedPolicy& policy) : policy_(policy) {
    policy_.set_deterministic(true);
  }
  ~DeterministicScope() { policy_.set_deterministic(false); }
  DeterministicScope(const DeterministicScope&) = delete;
  DeterministicScope& operator=(const DeterministicScope&) = delete;

 private:
  LearnedPolicy& policy_;
};

}  // namespace dfc::actor
