// The precision of the nn core's gradient-free products (config field `matmul_precision`):
//   kFp32           every product in float32 (the default; bit-identical to dfc before bf16);
//   kBf16Inference  the products of the passes that never produce a gradient (the target flow
//                   critic's Bellman ODE, the BC flow's K-step distillation target, the actors'
//                   one-step policy forward) take bfloat16 inputs, float32 products and float32
//                   accumulation (gemm_bf16.h); every pass that produces a gradient stays float32.
// A request is only honoured where the active kernel set has bf16 dot products (avx512_bf16,
// isa.h): elsewhere EffectivePrecision gives kFp32 and the fp32 kernels run, so on AVX2-only CPUs
// nothing changes. The caller logs the fallback once (it knows its process's log).
//
// SetBf16Emulation is the tests' hook: with it on, the bf16 path runs on every CPU through the
// portable emulation (inputs rounded to bf16, float32 products and sums), so that the bf16 path's
// correctness tests run on CPUs without the instruction (Zen 3) too. Not for production: the
// emulation is slower than the fp32 kernels. Thread-safety: the getters may be called from any
// thread; SetBf16Emulation must not race with nn calls.
#pragma once

#include <string>
#include <string_view>

namespace dfc::nn {

enum class MatmulPrecision { kFp32 = 0, kBf16Inference = 1 };

const char* MatmulPrecisionName(MatmulPrecision precision);  // "fp32", "bf16_inference"
// "fp32" / "bf16_inference" -> *precision; false for anything else.
bool ParseMatmulPrecision(std::string_view name, MatmulPrecision* precision);

// Whether the bf16 GEMM (gemm_bf16.h) runs here: natively on the active set, or emulated.
bool Bf16Available();
// Whether the bf16 GEMM runs the emulation (SetBf16Emulation on, or no native set: tests only).
bool Bf16Emulated();
// The precision the nn core runs for `requested` under the active kernel set.
MatmulPrecision EffectivePrecision(MatmulPrecision requested);
// "avx512_bf16 / bf16_inference" style description of what runs for `requested`, for logs,
// config.txt, bench headers and dfc monitor: "<kernel set> / <effective precision>" plus
// " (bf16_inference requested; <set> has no bf16: fp32)" when it falls back.
std::string DescribePrecision(MatmulPrecision requested);

// Tests' hook (see above).
void SetBf16Emulation(bool on);

}  // namespace dfc::nn
