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
  DFC_CHECK(batch.rows == o_.batch_size)
      << "batch of " << batch.rows << " rows, agent built for " << o_.batch_size;
  metrics.clear();
  BellmanSamples(batch, metrics);                       // 1-3
  const double flow_loss = FlowCriticGradients(batch);  // 4
  metrics.emplace_back("flow_critic_loss", flow_loss);
  if (!std::isfinite(flow_loss)) return NonFiniteLoss("flow_critic_loss");
  flow_.AdamStep();
  double main_mean = 0;
  const double main_loss = MainCriticGradients(batch, &main_mean);  // 5
  metrics.emplace_back("main_critic_loss", main_loss);
  metrics.emplace_back("main_critic_mean", main_mean);
  if (!std::isfinite(main_loss)) return NonFiniteLoss("main_critic_loss");
  main_.AdamStep();
  const double actor_loss = ActorGradients(batch, metrics);  // 6-7
  metrics.emplace_back("actor_loss", actor_loss);
  if (!std::isfinite(actor_loss)) return NonFiniteLoss("actor_loss");
  actor_.AdamStep();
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
