// The kernel sets of the nn core and which one runs. A kernel set is one instruction set's
// implementation of every fast path (GEMM micro-kernels, the fused GELU / LayerNorm passes, the
// return ODE's element-wise passes, the FMA peak): `avx512_bf16` (the avx512 set plus AVX512_BF16's
// dot products for the bf16 GEMM, gemm_bf16.h: its float32 kernels ARE the avx512 set's, so fp32
// results are the same bit for bit), `avx512` (AVX-512F/DQ/BW/VL + FMA), `avx2` (AVX2 + FMA3) and
// `portable` (any CPU and compiler: GCC / Clang vector extensions, SSE2 on x86-64's baseline, NEON
// on ARM). The binary is built for x86-64's baseline; the avx2 and avx512 files alone are compiled
// with their ISA's flags, and nothing calls into them before the CPU has been checked here.
//
// Choice: the environment variable DFC_KERNELS=auto|avx512_bf16|avx512|avx2|portable, read at the
// first call
// (auto, the default: the widest set this CPU and OS support). Naming a set the CPU lacks, or an
// unknown name, is an error: ActiveIsa() then prints the message and exits with status 2, and the
// dfc front end checks it before any command runs (CheckKernelsEnvironment). SetActiveIsa is the
// tests' and benchmarks' override. Thread-safety: ActiveIsa() may be called from any thread;
// SetActiveIsa must not race with nn calls (set it between them), and packed forms made under one
// set (SgemmPackB, inference workspaces) must not be used under another.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace dfc::nn {

// Ordered by width: a set includes every set below it.
enum class KernelIsa { kPortable = 0, kAvx2 = 1, kAvx512 = 2, kAvx512Bf16 = 3 };
inline constexpr int kKernelIsaCount = 4;

const char* KernelIsaName(KernelIsa isa);  // "portable", "avx2", "avx512", "avx512_bf16"

// The set whose float32 kernels `isa` runs: avx512 for avx512_bf16, else `isa` itself. Every
// float32 dispatch (GEMM, element-wise passes, FMA peak) goes through it.
KernelIsa Fp32Isa(KernelIsa isa);
// Whether `isa` has bf16 dot products of its own (avx512_bf16).
bool IsaHasBf16(KernelIsa isa);

// Whether this CPU (and its OS's saved register state) runs the set; portable always.
bool CpuHasIsa(KernelIsa isa);
// The widest set CpuHasIsa accepts.
KernelIsa BestCpuIsa();
// The distinct float32 kernel sets this CPU runs, portable first: what the float32 tests
// parameterise over (avx512_bf16 is left out: its float32 kernels are avx512's, run once).
std::vector<KernelIsa> CpuIsas();
// The sets with bf16 dot products this CPU runs (avx512_bf16 or none): what the native bf16 tests
// parameterise over.
std::vector<KernelIsa> CpuBf16Isas();

// The set a DFC_KERNELS value selects on a CPU whose widest set is `best`: empty or "auto" gives
// `best`. On an unknown name or a set above `best`, returns false and sets *error to a message
// that names the value, what this CPU has and the fix. Pure, so tests can try any CPU.
bool ResolveKernelIsa(std::string_view value, KernelIsa best, KernelIsa* isa, std::string* error);

// The set in use (see above).
KernelIsa ActiveIsa();
// Overrides the choice (DFC_CHECK: the CPU must have it).
void SetActiveIsa(KernelIsa isa);
// Empty when DFC_KERNELS is unset or valid here, else ResolveKernelIsa's message.
std::string CheckKernelsEnvironment();

}  // namespace dfc::nn
