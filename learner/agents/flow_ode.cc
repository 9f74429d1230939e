#include "learner/agents/flow_ode.h"

#include "common/parallel.h"

namespace dfc::learner {

template <typename T>
void EulerIntegrate(const nn::Mlp<T>& field, int rows, int cond_dim, int x_dim, int steps, T* input,
                    T* x, T* velocity, nn::InferenceWorkspace<T>& ws) {
  const int width = cond_dim + x_dim + 1;
  const T dt = T(1) / static_cast<T>(steps);
  for (int k = 0; k < steps; ++k) {
    const T t = static_cast<T>(k) * dt;
    for (int r = 0; r < rows; ++r) {
      T* row = input + static_cast<long>(r) * width + cond_dim;
      for (int d = 0; d < x_dim; ++d) row[d] = x[static_cast<long>(r) * x_dim + d];
      row[x_dim] = t;
    }
    field.Infer(input, rows, velocity, ws);
    const long n = static_cast<long>(rows) * x_dim;
    for (long i = 0; i < n; ++i) x[i] += dt * velocity[i];
  }
}

template void EulerIntegrate<float>(const nn::Mlp<float>&, int, int, int, int, float*, float*,
                                    float*, nn::InferenceWorkspace<float>&);
template void EulerIntegrate<double>(const nn::Mlp<double>&, int, int, int, int, double*, double*,
                                     double*, nn::InferenceWorkspace<double>&);

}  // namespace dfc::learner
