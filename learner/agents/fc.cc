#include "learner/agents/fc.h"

#include <cmath>

#include "learner/agents/actor_phase.h"

namespace dfc::learner {

template <typename T>
FcAgent<T>::FcAgent(const AgentOptions& o) : Base(o), flow_(o, /*actor_gradient=*/true) {}

template <typename T>
void FcAgent<T>::BellmanSamples(const BatchView<T>& batch, StepMetrics& metrics) {
  metrics.emplace_back("bellman_mean",
                       flow_.BellmanSamples(batch, this->NextActions(batch, rng_), rng_));
}

template <typename T>
double FcAgent<T>::FlowCriticGradients(const BatchView<T>& batch) {
  return flow_.Gradients(batch, rng_);
}

template <typename T>
double FcAgent<T>::ActorGradients(const BatchView<T>& batch, StepMetrics& metrics) {
  // Q(s, a_pi) = the mean of M ODE samples of the updated online flow critic, differentiated
  // through its K Euler steps.
  return ActorPhase(actor_, flow_, batch, o_.alpha, rng_, metrics);
}

template <typename T>
Status FcAgent<T>::TrainStep(const BatchView<T>& batch, StepMetrics& metrics) {
  this->BeginStep(batch, metrics);
  BellmanSamples(batch, metrics);  // 1-3
  DFC_RETURN_IF_ERROR(
      this->Update(flow_, "flow_critic_loss", FlowCriticGradients(batch), metrics));  // 4
  // 5-6, through the updated critic
  DFC_RETURN_IF_ERROR(this->Update(actor_, "actor_loss", ActorGradients(batch, metrics), metrics));
  this->CommitStep();    // every part's update is kept; then the EMA moves
  flow_.UpdateTarget();  // 7
  return Status::Ok();
}

template <typename T>
void FcAgent<T>::ReturnSamples(const T* obs, const T* action, T* flow_sorted) {
  flow_.ReturnSamples(obs, action, rng_, flow_sorted);
}

template <typename T>
ReturnDistribution FcAgent<T>::Inspect(const T* obs, const T* action) {
  std::vector<T> flow(o_.num_return_samples);
  ReturnSamples(obs, action, flow.data());
  return MakeDistribution<T>({}, flow);  // FC's actor maximises the flow samples' mean
}

template class FcAgent<float>;
template class FcAgent<double>;

}  // namespace dfc::learner
