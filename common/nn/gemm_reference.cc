#include "common/nn/gemm.h"

namespace dfc::nn {

template <typename T>
void GemmReference(Trans ta, Trans tb, int m, int n, int k, T alpha, const T* a, int lda,
                   const T* b, int ldb, T beta, T* c, int ldc, const T* bias) {
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < n; ++j) {
      T acc = 0;
      for (int p = 0; p < k; ++p) {
        const T av = ta == Trans::kNo ? a[i * lda + p] : a[p * lda + i];
        const T bv = tb == Trans::kNo ? b[p * ldb + j] : b[j * ldb + p];
        acc += av * bv;
      }
      T out = alpha * acc;
      if (beta != T{0}) out += beta * c[i * ldc + j];
      if (bias != nullptr) out += bias[j];
      c[i * ldc + j] = out;
    }
  }
}

template void GemmReference<float>(Trans, Trans, int, int, int, float, const float*, int,
                                   const float*, int, float, float*, int, const float*);
template void GemmReference<double>(Trans, Trans, int, int, int, double, const double*, int,
                                    const double*, int, double, double*, int, const double*);

}  // namespace dfc::nn
