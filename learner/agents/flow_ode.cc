#include "learner/agents/flow_ode.h"

#include <algorithm>

#include "common/check.h"
#include "learner/agents/flow_actor.h"
#include "learner/agents/rows.h"

namespace dfc::learner {

template <typename T>
void EulerIntegrate(const nn::Mlp<T>& field, int rows, int cond_dim, int x_dim, int steps, T* input,
                    T* x, T* velocity, nn::InferenceWorkspace<T>& ws) {
  DFC_CHECK(field.spec().input_dim == cond_dim + x_dim + 1 && field.spec().output_dim == x_dim)
      << "vector field " << field.spec().DebugString() << " for cond " << cond_dim << ", x "
      << x_dim;
  field.IntegrateEuler(input, x, rows, steps, velocity, ws);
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
