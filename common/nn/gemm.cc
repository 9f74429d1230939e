// Temporary: forwards to the reference until the packed micro-kernel lands.
#include "common/nn/gemm.h"

namespace dfc::nn {

void Sgemm(Trans ta, Trans tb, int m, int n, int k, float alpha, const float* a, int lda,
           const float* b, int ldb, float beta, float* c, int ldc, const float* bias) {
  GemmReference<float>(ta, tb, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc, bias);
}

std::string SgemmKernelName() { return "reference"; }

}  // namespace dfc::nn
