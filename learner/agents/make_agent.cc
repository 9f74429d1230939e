// MakeAgent: the float agents behind the trainer's Agent interface.
#include <memory>
#include <string>

#include "learner/agents/agent.h"
#include "learner/agents/agent_registry.h"
#include "learner/agents/agent_types.h"

namespace dfc::learner {
namespace {

template <typename Impl>
class AgentFor : public Agent {
 public:
  explicit AgentFor(const AgentOptions& options) : impl_(options) {}
  const char* name() const override { return impl_.name(); }
  Status TrainStep(const Batch& batch, StepMetrics& metrics) override {
    return impl_.TrainStep(View(batch), metrics);
  }
  void Act(const float* obs, int rows, float* actions) override { impl_.Act(obs, rows, actions); }
  std::vector<StateTensor> State() override { return impl_.State(); }
  std::vector<std::pair<std::string, std::int64_t*>> Counters() override {
    return impl_.Counters();
  }
  Rng& rng() override { return impl_.rng(); }
  double MacsPerStep() const override { return impl_.MacsPerStep(); }
  const AgentOptions& options() const override { return impl_.options(); }
  ReturnDistribution Inspect(const float* obs, const float* action) override {
    return impl_.Inspect(obs, action);
  }

 private:
  Impl impl_;
};

}  // namespace

StatusOr<std::unique_ptr<Agent>> MakeAgent(const AgentOptions& options) {
  if (options.obs_dim <= 0 || options.action_dim <= 0) {
    return Status::Error("agent needs positive observation and action dims");
  }
  return VisitAgentType<float>(
      options.agent,
      [&]<typename Impl>() -> StatusOr<std::unique_ptr<Agent>> {
        return std::unique_ptr<Agent>(new AgentFor<Impl>(options));
      },
      StatusOr<std::unique_ptr<Agent>>(Status::Error("unknown agent '" + options.agent +
                                                     "': set agent to one of " + AgentNames())));
}

}  // namespace dfc::learner
