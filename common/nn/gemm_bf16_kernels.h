// Internal to the bf16 GEMM (gemm_bf16.h): the micro-kernel interface shared by the driver
// (gemm_bf16.cc) and the kernel files (gemm_bf16_emulated.cc, the portable emulation;
// gemm_bf16_avx512.cc, vdpbf16ps). Not part of the nn API.
#pragma once

#include "common/nn/gemm_bf16.h"

namespace dfc::nn::gemm_internal {

// rows (<= mr) x cols (<= kBf16Nr) tile of C = A * B_panel + beta * C (+ bias[j]): A row r at
// a + r * lda (bf16, kp pairs), b_panel one packed panel (kp pairs x 32 columns). beta == 0 never
// reads C; columns >= cols are never touched.
using Bf16MicroFn = void (*)(int kp, const Bf16* a, long lda, const Bf16* b_panel, int rows,
                             int cols, float beta, const float* bias, float* c, int ldc);
using Bf16ConvertFn = void (*)(const float* x, std::size_t n, Bf16* out);

struct Bf16KernelSet {
  const char* name;  // Bf16KernelName()
  int mr;            // tile height
  Bf16MicroFn micro;
  Bf16ConvertFn convert;
};

const Bf16KernelSet& EmulatedBf16Kernels();
const Bf16KernelSet& Avx512Bf16Kernels();  // call only where the CPU has AVX512_BF16
// The set in use: the emulation when Bf16Emulated(), else the native one.
const Bf16KernelSet& ActiveBf16Kernels();

}  // namespace dfc::nn::gemm_internal
