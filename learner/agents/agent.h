// Agent: what a trainer drives. One gradient step on a sampled batch, acting, and the state that a
// checkpoint must hold to resume a run exactly.
//
// Implementations (FqlAgent, DfcAgent, and the ablations FcAgent, DcAgent) own every network,
// target network, optimizer and preallocated buffer for their batch size: TrainStep allocates
// nothing. Thread-safety: none; one trainer thread drives an agent (the GEMMs inside use OpenMP).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "common/batch.h"
#include "common/nn/matmul_precision.h"
#include "common/rng.h"
#include "common/status.h"

namespace dfc::learner {

// What an agent is built from (filled from the run config; see learner/config.proto for the
// meaning and source of every default).
struct AgentOptions {
  std::string agent = "dfc";  // fql | dfc | fc | dc | sac
  int obs_dim = 0;
  int action_dim = 0;
  std::vector<int> hidden = {512, 512, 512, 512};
  bool actor_layer_norm = false;
  bool critic_layer_norm = true;
  double discount = 0.99;
  double target_tau = 0.005;
  double alpha = 10.0;
  int flow_steps = 10;
  bool q_agg_min = false;  // FQL: min over the ensemble for the target (else mean)
  int num_critics = 2;     // FQL's ensemble size
  bool normalize_q_loss = false;
  double actor_lr = 3e-4;
  double critic_lr = 3e-4;
  double flow_critic_lr = 1e-4;
  int num_return_samples = 51;  // M
  bool quantile_head = false;   // DFC main critic: M-output head instead of noise input
  double huber_kappa = 1.0;
  bool tau_per_sample = true;
  bool return_ode_strassen = true;  // the target ODE's products (nn::MatmulAlgorithm)
  // The gradient-free passes' products (the target critic's Bellman ODE, the BC flow's
  // distillation target, acting): a request, honoured where the kernel set has bf16.
  nn::MatmulPrecision matmul_precision = nn::MatmulPrecision::kFp32;
  double target_entropy_multiplier = 0.5;  // SAC: the entropy target is -this * action_dim
  int batch_size = 256;
  std::uint64_t seed = 0;
};

// Losses and statistics of one step, by name, in a fixed order per agent.
using StepMetrics = std::vector<std::pair<const char*, double>>;

// One named flat buffer of agent state (network parameters, Adam moments) for checkpoints.
template <typename T>
struct StateTensorT {
  std::string name;
  T* data;
  std::size_t size;
};
using StateTensor = StateTensorT<float>;

// A batch of transitions as the agents read it: row-major columns, `rows` rows. The float view of
// a Batch is View(batch); tests build double views of their own data.
template <typename T>
struct BatchView {
  int rows = 0;
#define DFC_VIEW_COLUMN(name, width) const T* name = nullptr;
  DFC_SAMPLE_COLUMNS(DFC_VIEW_COLUMN)
#undef DFC_VIEW_COLUMN
};

inline BatchView<float> View(const Batch& b) {
  BatchView<float> v;
  v.rows = b.rows;
#define DFC_VIEW_DATA(name, width) v.name = b.name.data();
  DFC_SAMPLE_COLUMNS(DFC_VIEW_DATA)
#undef DFC_VIEW_DATA
  return v;
}

// The return distribution an agent's critics give one (s, a) pair, for `dfc inspect`.
struct ReturnDistribution {
  std::vector<float> main;  // main critic's samples / quantiles, ascending (empty: FQL, FC)
  std::vector<float> flow;  // flow critic's ODE samples, ascending (DFC and FC only)
  double main_mean = 0;     // the value the actor maximises: FQL's ensemble mean, else a mean
};

// The trainer's view of an agent (float). MakeAgent builds FqlAgent<float>, DfcAgent<float>,
// FcAgent<float> or DcAgent<float> behind it.
class Agent {
 public:
  virtual ~Agent() = default;
  virtual const char* name() const = 0;

  // One gradient step. metrics is overwritten (its capacity is reused: no allocation after the
  // first call). All or nothing: a non-finite loss or gradient of any part returns an error naming
  // it (the loss, or the gradient and its network), and the step changes nothing — every
  // State() tensor and Counters() value, and rng(), are bitwise as before the call, so the next
  // call is the step this one would have been (docs/architecture.md, "A failed step changes
  // nothing"). The EMA targets move only once every part has stepped.
  virtual Status TrainStep(const Batch& batch, StepMetrics& metrics) = 0;

  // a = clip(mu(s, eps), -1, 1) for `rows` observations (rows <= the batch size), fresh eps.
  virtual void Act(const float* obs, int rows, float* actions) = 0;

  // Every buffer a checkpoint must save and restore, and the counters (steps of each Adam).
  virtual std::vector<StateTensor> State() = 0;
  virtual std::vector<std::pair<std::string, std::int64_t*>> Counters() = 0;
  virtual Rng& rng() = 0;

  // Multiply-adds of one TrainStep (for GFLOP/s reports).
  virtual double MacsPerStep() const = 0;

  virtual const AgentOptions& options() const = 0;
  virtual ReturnDistribution Inspect(const float* obs, const float* action) = 0;
};

// The agent named by options.agent (one of kAgentKinds, learner/agents/agent_registry.h), or an
// error naming the known ones.
StatusOr<std::unique_ptr<Agent>> MakeAgent(const AgentOptions& options);

}  // namespace dfc::learner
