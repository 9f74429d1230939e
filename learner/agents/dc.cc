#include "learner/agents/dc.h"

#include <cmath>

#include "learner/agents/actor_phase.h"

namespace dfc::learner {

template <typename T>
DcAgent<T>::DcAgent(const AgentOptions& o) : Base(o), main_(o, /*with_target=*/true) {}

template <typename T>
void DcAgent<T>::BellmanSamples(const BatchView<T>& batch, StepMetrics& metrics) {
  metrics.emplace_back("bellman_mean",
                       main_.BellmanSamples(batch, this->NextActions(batch, rng_), rng_));
}

template <typename T>
double DcAgent<T>::MainCriticGradients(const BatchView<T>& batch, double* main_mean) {
  return main_.Gradients(batch, main_.bellman_samples(), rng_, main_mean);
}

template <typename T>
double DcAgent<T>::ActorGradients(const BatchView<T>& batch, StepMetrics& metrics) {
  // Q(s, a_pi) = (1/M) sum_i Z(s, a_pi, xi_i), with the xi_i of the main-critic phase.
  return ActorPhase(actor_, main_, batch, o_.alpha, rng_, metrics);
}

template <typename T>
Status DcAgent<T>::TrainStep(const BatchView<T>& batch, StepMetrics& metrics) {
  this->BeginStep(batch, metrics);
  BellmanSamples(batch, metrics);  // 1-3
  double main_mean = 0;
  DFC_RETURN_IF_ERROR(this->Update(main_, "main_critic_loss",
                                   MainCriticGradients(batch, &main_mean), metrics));  // 4
  metrics.emplace_back("main_critic_mean", main_mean);
  DFC_RETURN_IF_ERROR(
      this->Update(actor_, "actor_loss", ActorGradients(batch, metrics), metrics));  // 5-6
  this->CommitStep();    // every part's update is kept; then the EMA moves
  main_.UpdateTarget();  // 7
  return Status::Ok();
}

template <typename T>
void DcAgent<T>::ReturnSamples(const T* obs, const T* action, T* main_sorted) {
  main_.ReturnSamples(obs, action, rng_, main_sorted);
}

template <typename T>
ReturnDistribution DcAgent<T>::Inspect(const T* obs, const T* action) {
  std::vector<T> main(o_.num_return_samples);
  ReturnSamples(obs, action, main.data());
  return MakeDistribution<T>(main, {});
}

template class DcAgent<float>;
template class DcAgent<double>;

}  // namespace dfc::learner
