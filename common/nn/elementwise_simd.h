// elementwise.h's kernels as templates on a kernel set's vector type V, instantiated once per set
// (elementwise_avx512.cc, elementwise_avx2.cc, elementwise_portable.cc) and vectorised by the
// compiler for that file's ISA (omp simd). V names the instantiation, so no two ISAs' code ever
// shares a symbol; nothing from <cmath> is used (its inline functions would).
#pragma once

#include "common/nn/elementwise.h"

namespace dfc::nn::elementwise_internal::simd_elementwise {

// One loop for both updates, so that they share their arithmetic bit for bit; kSave adds the
// copy before and the finiteness sum after: v * 0 is 0 for a finite v and NaN for NaN or inf
// (the build does not assume finite math, so the compiler may not fold it).
template <class V, bool kSave>
bool AdamLoop(long begin, long end, float* p, const float* g, float* m, float* v,
              const AdamScalars& s, const AdamSaved& saved) {
  const float b1 = s.b1, b2 = s.b2, c1 = s.one_minus_b1, c2 = s.one_minus_b2;
  const float step = s.step_size, inv = s.inv_sqrt_c2, eps = s.eps;
  float* const saved_p = saved.p;  // locals: a store through p cannot change them
  float* const saved_m = saved.m;
  float* const saved_v = saved.v;
  float check = 0.0f;
#pragma omp simd reduction(+ : check)
  for (long i = begin; i < end; ++i) {
    if constexpr (kSave) {
      saved_p[i] = p[i];
      saved_m[i] = m[i];
      saved_v[i] = v[i];
    }
    m[i] = b1 * m[i] + c1 * g[i];
    v[i] = b2 * v[i] + c2 * g[i] * g[i];
    p[i] -= step * m[i] / (__builtin_sqrtf(v[i]) * inv + eps);
    if constexpr (kSave) check += v[i] * 0.0f;
  }
  return check == 0.0f;
}

template <class V>
void AdamUpdate(long begin, long end, float* p, const float* g, float* m, float* v,
                const AdamScalars& s) {
  AdamLoop<V, false>(begin, end, p, g, m, v, s, AdamSaved{});
}

template <class V>
bool AdamUpdateSaving(long begin, long end, float* p, const float* g, float* m, float* v,
                      const AdamScalars& s, const AdamSaved& saved) {
  return AdamLoop<V, true>(begin, end, p, g, m, v, s, saved);
}

// Over the M targets in vector lanes (the sums in lane order): this loop is B M^2 pairs per
// batch, as costly as the critic's forward when scalar.
template <class V>
float QuantileHuberRow(const float* t, int m, float zi, float tau, float kappa, float* dz) {
  float gi = 0, row = 0;
#pragma omp simd reduction(+ : gi, row)
  for (int j = 0; j < m; ++j) {
    const float u = t[j] - zi;
    const float weight = u < 0.0f ? 1.0f - tau : tau;  // |tau - 1{u < 0}|
    const float au = u < 0.0f ? -u : u;
    const float huber = au <= kappa ? 0.5f * u * u : kappa * (au - 0.5f * kappa);
    const float dhuber = au <= kappa ? u : (u > 0.0f ? kappa : -kappa);  // dH/du
    row += weight * huber;
    gi -= weight * dhuber;  // du/dz_i = -1
  }
  *dz = gi;
  return row;
}

template <class V>
const ElementwiseKernels& Kernels() {
  static constexpr ElementwiseKernels kKernels{&AdamUpdate<V>, &AdamUpdateSaving<V>,
                                               &QuantileHuberRow<V>};
  return kKernels;
}

}  // namespace dfc::nn::elementwise_internal::simd_elementwise
