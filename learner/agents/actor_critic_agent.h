// ActorCriticAgent: what every agent is made of besides its critics — FQL's FlowActor, the
// agent's random stream, its options and the next-action buffer of its Bellman targets — and
// the parts of the agent interface that only go through its parts: Act, State, Counters,
// AppendTrace and MacsPerStep. An agent derives from it (CRTP) and lists its critics:
//
//   DFC = FlowActor + FlowCritic + MainCritic      FC  = FlowActor + FlowCritic
//   DC  = FlowActor + MainCritic (with target)     FQL = FlowActor + CriticEnsemble
//
//   class DfcAgent : public ActorCriticAgent<T, DfcAgent<T>> {
//     ...
//    private:
//     DFC_AGENT_PARTS(DfcAgent, flow_, main_)   // Critics(), and the base's members by name
//     FlowCritic<T> flow_;
//     MainCritic<T> main_;
//   };
//
// A critic part has AppendState, AppendCounters, AppendTrace and MacsPerStep, and the undoable
// update of failed_step.h (TryAdamStep, UndoStep, CommitStep). State, counters and trace list the
// critics first, then the actor, in Critics() order (checkpoint names do not depend on it).
//
// A step is all or nothing (docs/architecture.md, "A failed step changes nothing"). The parts
// update one after another, and a later part reads an earlier one's updated parameters (DFC's and
// DC's actor the updated main critic, FC's the updated flow critic), so each part's update is
// applied to its live parameters at once, with its Adam's undo copy written in the same pass
// (nn::Adam::TryStep). An agent's TrainStep is then
//
//   BeginStep; per part: its gradients, Update (record and check the loss, the undoable step,
//   which checks the gradients); CommitStep; the EMA targets
//
// and Update's error, at the first non-finite loss or gradient, has undone every part stepped
// so far and restored the agent's random stream: the parameters, targets, Adam moments and
// counters are bitwise those from before the step. Thread-safety: none, as the agents.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "common/aligned_buffer.h"
#include "common/rng.h"
#include "learner/agents/agent.h"
#include "learner/agents/failed_step.h"
#include "learner/agents/flow_actor.h"
#include "learner/agents/trace_parts.h"

namespace dfc::learner {

template <typename T, typename Derived>
class ActorCriticAgent {
 public:
  explicit ActorCriticAgent(const AgentOptions& o)
      : o_(o),
        rng_(o.seed),
        rng_at_step_(o.seed),
        actor_(o, o.seed),
        next_action_(static_cast<std::size_t>(o.batch_size) * o.action_dim) {}

  const AgentOptions& options() const { return o_; }
  Rng& rng() { return rng_; }
  FlowActor<T>& actor() { return actor_; }
  // clip(mu(s, eps)) with fresh eps for rows <= the batch size.
  void Act(const T* obs, int rows, T* actions) { actor_.Act(obs, rows, actions, rng_); }

  std::vector<StateTensorT<T>> State() {
    std::vector<StateTensorT<T>> out;
    std::apply([&](auto&... c) { (c.AppendState(out), ...); }, self().Critics());
    actor_.AppendState(out);
    return out;
  }
  std::vector<std::pair<std::string, std::int64_t*>> Counters() {
    std::vector<std::pair<std::string, std::int64_t*>> out;
    std::apply([&](auto&... c) { (c.AppendCounters(out), ...); }, self().Critics());
    actor_.AppendCounters(out);
    return out;
  }
  // Its networks and the last TrainStep's draws, for a step trace (learner/step_trace.h).
  void AppendTrace(TraceParts<T>& out) {
    std::apply([&](auto&... c) { (c.AppendTrace(out), ...); }, self().Critics());
    actor_.AppendTrace(out);
  }
  // The test seam (failed_step.h): the next steps meet `fault`; StepFault{} clears it.
  void set_fault_for_testing(const StepFault& fault) { fault_ = fault; }

  // Multiply-adds of one step: the next actions (B one-step rows), the critics' phases, the
  // actor's networks.
  double MacsPerStep() const {
    double macs = o_.batch_size * actor_.OneStepMacsPerRow();
    std::apply([&](const auto&... c) { ((macs += c.MacsPerStep()), ...); },
               static_cast<const Derived&>(*this).Critics());
    return macs + actor_.MacsPerStep();
  }

 protected:
  // The start of every TrainStep: the batch is the agent's size; metrics start empty; the random
  // stream is saved for an undo.
  void BeginStep(const BatchView<T>& batch, StepMetrics& metrics) {
    DFC_CHECK(batch.rows == o_.batch_size)
        << "batch of " << batch.rows << " rows, agent built for " << o_.batch_size;
    metrics.clear();
    rng_at_step_ = rng_;
  }
  // Records a part's loss under `name` and takes the part's undoable Adam step; at a non-finite
  // loss (the part is then not stepped) or gradient, undoes the step (UndoStep) and returns the
  // error naming it. The actor is a part too.
  template <typename Part>
  Status Update(Part& part, const char* name, double loss, StepMetrics& metrics) {
    metrics.emplace_back(name, loss);
    DFC_RETURN_IF_ERROR(CheckMetric(metrics.back()));
    return Step(part, name);
  }
  // Update's two halves, for an agent that computes every loss before any update (FQL).
  Status CheckMetric(std::pair<const char*, double>& metric) {
    if (CheckedFinite(fault_, metric)) return Status::Ok();
    return UndoStep(NonFiniteLossError(metric));
  }
  template <typename Part>
  Status Step(Part& part, const char* loss) {
    if (const char* network = TryPartStep<T>(fault_, loss, part)) {
      return UndoStep(NonFiniteGradientError(loss, network));
    }
    return Status::Ok();
  }
  // Keeps every part's update; then the EMA targets may move.
  void CommitStep() {
    std::apply([&](auto&... c) { (c.CommitStep(), ...); }, self().Critics());
    actor_.CommitStep();
  }

  // a' = clip(mu(s', eps')) for the batch's next observations: one per transition, shared by
  // its M Bellman samples. `rng` is the agent's stream unless the agent splits it.
  const T* NextActions(const BatchView<T>& batch, Rng& rng) {
    actor_.Act(batch.next_observations, o_.batch_size, next_action_.data(), rng);
    return next_action_.data();
  }

  AgentOptions o_;
  Rng rng_;
  Rng rng_at_step_;  // rng_ at BeginStep
  FlowActor<T> actor_;

 private:
  Derived& self() { return static_cast<Derived&>(*this); }
  // Puts back every part stepped this step (the others have nothing pending) and the random
  // stream; returns `error`.
  Status UndoStep(std::string error) {
    std::apply([&](auto&... c) { (c.UndoStep(), ...); }, self().Critics());
    actor_.UndoStep();
    rng_ = rng_at_step_;
    return Status::Error(std::move(error));
  }

  StepFault fault_;
  AlignedBuffer<T> next_action_;
};

// Inside an agent's class body: its base as Base, the base's members by their names, and the
// Critics() tuple of the listed parts.
#define DFC_AGENT_PARTS(Agent, ...)                \
  using Base = ActorCriticAgent<T, Agent<T>>;      \
  friend Base;                                     \
  using Base::actor_;                              \
  using Base::o_;                                  \
  using Base::rng_;                                \
  auto Critics() { return std::tie(__VA_ARGS__); } \
  auto Critics() const { return std::tie(__VA_ARGS__); }

// What Inspect returns: the main critic's and the flow critic's sorted samples (either may be
// empty) and the value the actor maximises, the mean of the main samples (of the flow samples
// when there is no main critic).
template <typename T>
ReturnDistribution MakeDistribution(const std::vector<T>& main, const std::vector<T>& flow) {
  ReturnDistribution d;
  d.main.assign(main.begin(), main.end());
  d.flow.assign(flow.begin(), flow.end());
  const std::vector<float>& value = d.main.empty() ? d.flow : d.main;
  const int m = static_cast<int>(value.size());
  for (float z : value) d.main_mean += z / m;
  return d;
}

}  // namespace dfc::learner
