#include "learner/agents/flow_actor.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "learner/agents/flow_ode.h"
#include "learner/agents/losses.h"
#include "learner/agents/state.h"

namespace dfc::learner {
namespace {

nn::MlpSpec ActorSpec(const AgentOptions& o, int input_dim) {
  return {.input_dim = input_dim,
          .hidden = o.hidden,
          .output_dim = o.action_dim,
          .layer_norm = o.actor_layer_norm};
}

// dst row r = [src row r (width w) | ...]: copies a column block into a wider row-major buffer.
template <typename T>
void PutColumns(T* dst, int dst_width, int offset, const T* src, int width, int rows) {
  for (int r = 0; r < rows; ++r) {
    std::memcpy(dst + static_cast<long>(r) * dst_width + offset, src + static_cast<long>(r) * width,
                sizeof(T) * width);
  }
}

}  // namespace

template <typename T>
void FillNormal(Rng& rng, T* out, long n) {
  for (long i = 0; i < n; ++i) out[i] = static_cast<T>(rng.Normal());
}

template <typename T>
FlowActor<T>::FlowActor(const AgentOptions& o, std::uint64_t seed)
    : o_(o),
      batch_(o.batch_size),
      bc_flow_(ActorSpec(o, o.obs_dim + o.action_dim + 1), seed + 101),
      one_step_(ActorSpec(o, o.obs_dim + o.action_dim), seed + 102),
      bc_adam_(bc_flow_.params().size(), {.learning_rate = o.actor_lr}),
      one_step_adam_(one_step_.params().size(), {.learning_rate = o.actor_lr}),
      bc_ws_(bc_flow_.MakeWorkspace(o.batch_size)),
      one_step_ws_(one_step_.MakeWorkspace(o.batch_size)),
      // The distillation target produces no gradient (the one-step policy regresses onto it): it
      // runs in the run's matmul_precision. Act stays fp32: it gives the Bellman target's next
      // actions, which matmul_precision leaves alone (the actors' own forward honours it).
      ode_ws_(bc_flow_.MakeInferenceWorkspace(o.batch_size, nn::MatmulAlgorithm::kClassic,
                                              o.matmul_precision)),
      act_ws_(one_step_.MakeInferenceWorkspace(o.batch_size)) {
  const std::size_t b = static_cast<std::size_t>(batch_), a = o.action_dim, s = o.obs_dim;
  bc_input_ = AlignedBuffer<T>(b * (s + a + 1));
  bc_target_ = AlignedBuffer<T>(b * a);
  bc_grad_ = AlignedBuffer<T>(b * a);
  x0_ = AlignedBuffer<T>(b * a);
  ode_input_ = AlignedBuffer<T>(b * (s + a + 1));
  ode_velocity_ = AlignedBuffer<T>(b * a);
  a_bc_ = AlignedBuffer<T>(b * a);
  pi_input_ = AlignedBuffer<T>(b * (s + a));
  a_pi_ = AlignedBuffer<T>(b * a);
  mu_grad_ = AlignedBuffer<T>(b * a);
  act_input_ = AlignedBuffer<T>(b * (s + a));
}

template <typename T>
double FlowActor<T>::ComputeBcFlowGrad(const T* obs, const T* actions, Rng& rng) {
  const int s = o_.obs_dim, a = o_.action_dim, w = s + a + 1;
  FillNormal(rng, x0_.data(), static_cast<long>(batch_) * a);
  PutColumns(bc_input_.data(), w, 0, obs, s, batch_);
  for (int r = 0; r < batch_; ++r) {
    const T t = static_cast<T>(rng.UniformDouble());
    T* row = bc_input_.data() + static_cast<long>(r) * w;
    for (int d = 0; d < a; ++d) {
      const T x0 = x0_[r * a + d], x1 = actions[r * a + d];
      row[s + d] = (T(1.0) - t) * x0 + t * x1;  // x_t
      bc_target_[r * a + d] = x1 - x0;          // the straight-path velocity
    }
    row[s + a] = t;
  }
  const T* v = bc_flow_.Forward(bc_input_.data(), batch_, bc_ws_);
  const double loss = MseLoss(v, bc_target_.data(), static_cast<long>(batch_) * a, bc_grad_.data());
  bc_flow_.ZeroGrad();
  bc_flow_.Backward(bc_grad_.data(), bc_ws_, nullptr);
  return loss;
}

template <typename T>
void FlowActor<T>::ComputeDistillTarget(const T* obs, Rng& rng) {
  DrawDistillNoise(obs, rng);
  IntegrateDistillTarget();
}

template <typename T>
void FlowActor<T>::DrawDistillNoise(const T* obs, Rng& rng) {
  const int s = o_.obs_dim, a = o_.action_dim;
  // eps: the one-step policy's noise and the ODE's start, shared (FQL).
  FillNormal(rng, a_bc_.data(), static_cast<long>(batch_) * a);
  PutColumns(pi_input_.data(), s + a, 0, obs, s, batch_);
  PutColumns(pi_input_.data(), s + a, s, a_bc_.data(), a, batch_);
  PutColumns(ode_input_.data(), s + a + 1, 0, obs, s, batch_);
}

template <typename T>
void FlowActor<T>::IntegrateDistillTarget() {
  const int s = o_.obs_dim, a = o_.action_dim;
  EulerIntegrate(bc_flow_, batch_, s, a, o_.flow_steps, ode_input_.data(), a_bc_.data(),
                 ode_velocity_.data(), ode_ws_);
  for (long i = 0; i < static_cast<long>(batch_) * a; ++i)
    a_bc_[i] = std::clamp(a_bc_[i], T(-1), T(1));
}

template <typename T>
const T* FlowActor<T>::ForwardOneStep(const T* /*obs: already in pi_input_*/) {
  const T* mu = one_step_.Forward(pi_input_.data(), batch_, one_step_ws_);
  for (long i = 0; i < static_cast<long>(batch_) * o_.action_dim; ++i) {
    a_pi_[i] = std::clamp(mu[i], T(-1.0), T(1.0));
  }
  return a_pi_.data();
}

template <typename T>
double FlowActor<T>::BackwardOneStep(const T* dq_da) {
  const long n = static_cast<long>(batch_) * o_.action_dim;
  const T* mu = one_step_ws_.output();
  const double distill = MseLoss(mu, a_bc_.data(), n, mu_grad_.data());
  const T alpha = static_cast<T>(o_.alpha);
  for (long i = 0; i < n; ++i) {
    // The Q term sees clip(mu): its gradient passes only where mu lies inside [-1, 1].
    const T pass = (mu[i] > T(-1.0) && mu[i] < T(1.0)) ? T(1.0) : T(0.0);
    mu_grad_[i] = alpha * mu_grad_[i] + pass * dq_da[i];
  }
  one_step_.ZeroGrad();
  one_step_.Backward(mu_grad_.data(), one_step_ws_, nullptr);
  return distill;
}

template <typename T>
void FlowActor<T>::AdamStep() {
  bc_adam_.Step(bc_flow_.params(), bc_flow_.grads());
  one_step_adam_.Step(one_step_.params(), one_step_.grads());
}

template <typename T>
const char* FlowActor<T>::TryAdamStep() {
  if (!bc_adam_.TryStep(bc_flow_.params(), bc_flow_.grads())) return "actor/bc_flow";
  if (!one_step_adam_.TryStep(one_step_.params(), one_step_.grads())) return "actor/one_step";
  return nullptr;
}

template <typename T>
void FlowActor<T>::UndoStep() {
  bc_adam_.Undo(bc_flow_.params());
  one_step_adam_.Undo(one_step_.params());
}

template <typename T>
void FlowActor<T>::CommitStep() {
  bc_adam_.Commit();
  one_step_adam_.Commit();
}

template <typename T>
void FlowActor<T>::PoisonGradientForTesting(T value) {
  one_step_.grads()[one_step_.grads().size() / 2] = value;
}

template <typename T>
void FlowActor<T>::Act(const T* obs, int rows, T* actions, Rng& rng) {
  const int s = o_.obs_dim, a = o_.action_dim;
  for (int r = 0; r < rows; ++r) {
    T* row = act_input_.data() + static_cast<long>(r) * (s + a);
    std::memcpy(row, obs + static_cast<long>(r) * s, sizeof(T) * s);
    FillNormal(rng, row + s, a);
  }
  one_step_.Infer(act_input_.data(), rows, actions, act_ws_);
  for (long i = 0; i < static_cast<long>(rows) * a; ++i)
    actions[i] = std::clamp(actions[i], T(-1), T(1));
}

template <typename T>
void FlowActor<T>::AppendState(std::vector<StateTensorT<T>>& out) {
  AppendNetworkState(out, "actor/bc_flow", bc_flow_, bc_adam_);
  AppendNetworkState(out, "actor/one_step", one_step_, one_step_adam_);
}

template <typename T>
void FlowActor<T>::AppendCounters(std::vector<std::pair<std::string, std::int64_t*>>& out) {
  out.emplace_back("actor/bc_flow/adam_step", bc_adam_.mutable_step());
  out.emplace_back("actor/one_step/adam_step", one_step_adam_.mutable_step());
}

template <typename T>
void FlowActor<T>::AppendTrace(TraceParts<T>& out) {
  const int s = o_.obs_dim, a = o_.action_dim;
  out.nets.push_back({"bc_flow", &bc_flow_, &bc_adam_, nullptr});
  out.nets.push_back({"one_step", &one_step_, &one_step_adam_, nullptr});
  out.draws.push_back(ColumnsDraw("next_eps", act_input_.data(), batch_, s + a, s, a));
  out.draws.push_back(BufferDraw("bc_x0", x0_.data(), {batch_, a}));
  out.draws.push_back(ColumnDraw("bc_t", bc_input_.data(), batch_, s + a + 1, s + a, {batch_}));
  out.draws.push_back(ColumnsDraw("distill_eps", pi_input_.data(), batch_, s + a, s, a));
}

template <typename T>
double FlowActor<T>::MacsPerStep() const {
  const double b = batch_;
  // BC flow fwd+bwd (3x), K-step ODE forwards, one-step policy fwd+bwd (3x).
  return b * (3 * bc_flow_.MacsPerRow() + o_.flow_steps * bc_flow_.MacsPerRow() +
              3 * one_step_.MacsPerRow());
}

template void FillNormal<float>(Rng&, float*, long);
template void FillNormal<double>(Rng&, double*, long);
template class FlowActor<float>;
template class FlowActor<double>;

}  // namespace dfc::learner
