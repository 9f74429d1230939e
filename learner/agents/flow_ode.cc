#include "learner/agents/flow_ode.h"

#include <algorithm>

#include "learner/agents/flow_actor.h"
#include "learner/agents/rows.h"

namespace dfc::learner {

template <typename T>
void EulerIntegrate(const nn::Mlp<T>& field, int rows, int cond_dim, int x_dim, int steps, T* input,
                    T* x, T* velocity, nn::InferenceWorkspace<T>& ws) {
  const int width = cond_dim + x_dim + 1;
  const T dt = T(1) / static_cast<T>(steps);
  field.PackForInference(ws);  // the field is fixed over the steps: its kernels are packed once
  for (int k = 0; k < steps; ++k) {
    const T t = static_cast<T>(k) * dt;
    for (int r = 0; r < rows; ++r) {
      T* row = input + static_cast<long>(r) * width + cond_dim;
      for (int d = 0; d < x_dim; ++d) row[d] = x[static_cast<long>(r) * x_dim + d];
      row[x_dim] = t;
    }
    field.InferPacked(input, rows, velocity, ws);
    const long n = static_cast<long>(rows) * x_dim;
    for (long i = 0; i < n; ++i) x[i] += dt * velocity[i];
  }
}

template <typename T>
void SampleFlowReturns(const nn::Mlp<T>& field, const T* obs, const T* action, int s, int a, int m,
                       int steps, Rng& rng, T* input, T* velocity, T* out) {
  PutCondition(obs, action, 1, m, s, a, s + a + 2, input);
  FillNormal(rng, out, m);
  nn::InferenceWorkspace<T> ws = field.MakeInferenceWorkspace(m);  // inspection only, not training
  EulerIntegrate(field, m, s + a, 1, steps, input, out, velocity, ws);
  std::sort(out, out + m);
}

template void SampleFlowReturns<float>(const nn::Mlp<float>&, const float*, const float*, int, int,
                                       int, int, Rng&, float*, float*, float*);
template void SampleFlowReturns<double>(const nn::Mlp<double>&, const double*, const double*, int,
                                        int, int, int, Rng&, double*, double*, double*);
template void EulerIntegrate<float>(const nn::Mlp<float>&, int, int, int, int, float*, float*,
                                    float*, nn::InferenceWorkspace<float>&);
template void EulerIntegrate<double>(const nn::Mlp<double>&, int, int, int, int, double*, double*,
                                     double*, nn::InferenceWorkspace<double>&);

}  // namespace dfc::learner
