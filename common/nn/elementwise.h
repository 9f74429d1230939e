// The nn core's element-wise training kernels that are not layers: Adam's update and one row of
// the quantile Huber loss. Each kernel set (isa.h) has its own copy, the same loop compiled for
// its ISA (elementwise_simd.h in elementwise_avx512.cc, elementwise_avx2.cc,
// elementwise_portable.cc); these functions run the active set's. Stateless and thread-safe on
// disjoint outputs; element-wise, so their results do not depend on how a caller splits them.
#pragma once

namespace dfc::nn {

// The folded scalars of one Adam step (adam.cc): p -= step_size m / (sqrt(v) inv_sqrt_c2 + eps).
struct AdamScalars {
  float b1, b2, one_minus_b1, one_minus_b2, step_size, inv_sqrt_c2, eps;
};

// Elements [begin, end) of m, v and p updated from g.
void AdamUpdate(long begin, long end, float* p, const float* g, float* m, float* v,
                const AdamScalars& s);

// Where an undoable Adam step (Adam::TryStep) saves the values it overwrites.
struct AdamSaved {
  float* p;
  float* m;
  float* v;
};

// AdamUpdate, the same arithmetic, that first copies p, m and v of [begin, end) to `saved`.
// Returns false when an updated v is NaN or infinite (a non-finite gradient, or g^2 overflowing).
bool AdamUpdateSaving(long begin, long end, float* p, const float* g, float* m, float* v,
                      const AdamScalars& s, const AdamSaved& saved);

// One predicted quantile z_i (fraction tau) against the m targets t[0..m): returns the sum over j
// of |tau - 1{u < 0}| H_kappa(u), u = t_j - z_i, and sets *dz to its derivative in z_i. The sums
// run in a fixed lane order, the same for any caller.
float QuantileHuberRow(const float* t, int m, float zi, float tau, float kappa, float* dz);

namespace elementwise_internal {
struct ElementwiseKernels {
  void (*adam_update)(long, long, float*, const float*, float*, float*, const AdamScalars&);
  bool (*adam_update_saving)(long, long, float*, const float*, float*, float*, const AdamScalars&,
                             const AdamSaved&);
  float (*quantile_huber_row)(const float*, int, float, float, float, float*);
};
const ElementwiseKernels& Avx512Elementwise();
const ElementwiseKernels& Avx2Elementwise();
const ElementwiseKernels& PortableElementwise();
}  // namespace elementwise_internal

}  // namespace dfc::nn
