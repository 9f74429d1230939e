#include "learner/agents/fql.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <string>
#include <thread>

#include "common/parallel.h"

namespace dfc::learner {

template <typename T>
FqlAgent<T>::FqlAgent(const AgentOptions& o) : Base(o), critics_(o) {}

template <typename T>
Status FqlAgent<T>::TrainStep(const BatchView<T>& batch, StepMetrics& metrics) {
  this->BeginStep(batch, metrics);
  Losses(batch, metrics);
  for (auto& metric : metrics) DFC_RETURN_IF_ERROR(this->CheckMetric(metric));
  // Every gradient is from the pre-update parameters, so the order of the steps does not matter;
  // a non-finite gradient of the actor undoes the critics' step.
  DFC_RETURN_IF_ERROR(this->Step(critics_, "critic_loss"));
  DFC_RETURN_IF_ERROR(this->Step(actor_, "actor_loss"));
  this->CommitStep();
  critics_.UpdateTargets();
  return Status::Ok();
}

template <typename T>
Status FqlAgent<T>::ComputeGradients(const BatchView<T>& batch, StepMetrics& metrics) {
  DFC_CHECK(batch.rows == o_.batch_size)
      << "batch of " << batch.rows << " rows, agent built for " << o_.batch_size;
  Losses(batch, metrics);
  return AllMetricsFinite(metrics);
}

template <typename T>
void FqlAgent<T>::Losses(const BatchView<T>& batch, StepMetrics& metrics) {
  // Two streams drawn from the agent's: the critic half and the actor half below may run at once,
  // and each must see the same numbers whichever runs first.
  Rng critic_rng = rng_.Split();
  Rng actor_rng = rng_.Split();
  // The one-step policy's action a_pi = clip(mu(s, eps)), which the critic half's Q term needs.
  actor_.DrawDistillNoise(batch.observations, actor_rng);
  const T* a_pi = actor_.ForwardOneStep(batch.observations);
  double critic_loss = 0, q_mean = 0, q_pi_mean = 0, bc_loss = 0, distill = 0;
  T q_scale = T(1.0);
  std::atomic<bool> dq_ready{false};  // the critic half's dQ/da (scaled) is complete
  auto critic_half = [&] {
    // First the actor's Q term through the frozen (pre-update) critics, dQ/da at a_pi, which the
    // actor half's last part waits for; it reads the critics' parameters only, not their
    // gradients, so it may come before the critic loss.
    q_pi_mean = critics_.QTermGradient(batch.observations, a_pi, &q_scale);
    dq_ready.store(true, std::memory_order_release);
    // Critic target at a' = clip(mu(s', eps')), then the critic loss.
    critic_loss = critics_.Gradients(batch, this->NextActions(batch, critic_rng), &q_mean);
  };
  auto actor_half = [&] {
    // BC flow loss and the distillation target: the actor's networks only; then the one-step
    // policy's backward, once the critic half has dQ/da (ready long before: it is that half's
    // first part, and that half runs first when the two run one after the other).
    bc_loss = actor_.ComputeBcFlowGrad(batch.observations, batch.actions, actor_rng);
    actor_.IntegrateDistillTarget();
    while (!dq_ready.load(std::memory_order_acquire)) std::this_thread::yield();
    distill = actor_.BackwardOneStep(critics_.dq_da());
  };
  RunSideBySide(critic_half, actor_half);
  const double actor_loss = bc_loss + o_.alpha * distill - q_scale * q_pi_mean;
  metrics.clear();
  metrics.emplace_back("critic_loss", critic_loss);
  metrics.emplace_back("actor_loss", actor_loss);
  metrics.emplace_back("bc_flow_loss", bc_loss);
  metrics.emplace_back("distill_loss", distill);
  metrics.emplace_back("q_mean", q_mean);
  metrics.emplace_back("q_pi_mean", q_pi_mean);
}

template <typename T>
void FqlAgent<T>::QValues(const T* obs, const T* actions, int rows, T* q) {
  critics_.QValues(obs, actions, rows, q);
}

template <typename T>
ReturnDistribution FqlAgent<T>::Inspect(const T* obs, const T* action) {
  T q = 0;
  QValues(obs, action, 1, &q);
  ReturnDistribution d;
  d.main_mean = static_cast<double>(q);
  return d;
}

template class FqlAgent<float>;
template class FqlAgent<double>;

}  // namespace dfc::learner
