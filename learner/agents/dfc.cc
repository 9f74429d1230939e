#include "learner/agents/dfc.h"

#include <cmath>

#include "learner/agents/actor_phase.h"

namespace dfc::learner {

template <typename T>
DfcAgent<T>::DfcAgent(const AgentOptions& o)
    : Base(o), flow_(o, /*actor_gradient=*/false), main_(o, /*with_target=*/false) {}

template <typename T>
void DfcAgent<T>::BellmanSamples(const BatchView<T>& batch, StepMetrics& metrics) {
  metrics.emplace_back("bellman_mean",
                       flow_.BellmanSamples(batch, this->NextActions(batch, rng_), rng_));
}

template <typename T>
double DfcAgent<T>::FlowCriticGradients(const BatchView<T>& batch) {
  return flow_.Gradients(batch, rng_);
}

template <typename T>
double DfcAgent<T>::MainCriticGradients(const BatchView<T>& batch, double* main_mean) {
  return main_.Gradients(batch, flow_.bellman_samples(), rng_, main_mean);
}

template <typename T>
double DfcAgent<T>::ActorGradients(const BatchView<T>& batch, StepMetrics& metrics) {
  // Q(s, a_pi) = (1/M) sum_i Z(s, a_pi, xi_i), with the xi_i of the main-critic phase.
  return ActorPhase(actor_, main_, batch, o_.alpha, rng_, metrics);
}

template <typename T>
Status DfcAgent<T>::TrainStep(const BatchView<T>& batch, StepMetrics& metrics) {
  this->BeginStep(batch, metrics);
  BellmanSamples(batch, metrics);  // 1-3
  DFC_RETURN_IF_ERROR(
      this->Update(flow_, "flow_critic_loss", FlowCriticGradients(batch), metrics));  // 4
  double main_mean = 0;
  DFC_RETURN_IF_ERROR(this->Update(main_, "main_critic_loss",
                                   MainCriticGradients(batch, &main_mean), metrics));  // 5
  metrics.emplace_back("main_critic_mean", main_mean);
  DFC_RETURN_IF_ERROR(
      this->Update(actor_, "actor_loss", ActorGradients(batch, metrics), metrics));  // 6-7
  this->CommitStep();    // every part's update is kept; then the EMA moves
  flow_.UpdateTarget();  // 8
  return Status::Ok();
}

template <typename T>
void DfcAgent<T>::ReturnSamples(const T* obs, const T* action, T* main_sorted, T* flow_sorted) {
  main_.ReturnSamples(obs, action, rng_, main_sorted);
  flow_.ReturnSamples(obs, action, rng_, flow_sorted);
}

template <typename T>
ReturnDistribution DfcAgent<T>::Inspect(const T* obs, const T* action) {
  const int m = o_.num_return_samples;
  std::vector<T> main(m), flow(m);
  ReturnSamples(obs, action, main.data(), flow.data());
  return MakeDistribution(main, flow);
}

template class DfcAgent<float>;
template class DfcAgent<double>;

}  // namespace dfc::learner
