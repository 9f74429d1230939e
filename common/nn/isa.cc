#include "common/nn/isa.h"

#include <atomic>
#include <cstdio>
#include <cstdlib>

#include "common/check.h"

namespace dfc::nn {
namespace {

constexpr const char* kNames[kKernelIsaCount] = {"portable", "avx2", "avx512", "avx512_bf16"};

// -1: not chosen yet (the first ActiveIsa call reads DFC_KERNELS).
std::atomic<int> g_active{-1};

}  // namespace

const char* KernelIsaName(KernelIsa isa) { return kNames[static_cast<int>(isa)]; }

KernelIsa Fp32Isa(KernelIsa isa) {
  return isa == KernelIsa::kAvx512Bf16 ? KernelIsa::kAvx512 : isa;
}

bool IsaHasBf16(KernelIsa isa) { return isa == KernelIsa::kAvx512Bf16; }

bool CpuHasIsa(KernelIsa isa) {
  switch (isa) {
    case KernelIsa::kPortable:
      return true;
#if DFC_X86_KERNELS
    // libgcc's feature bits include the OS check (XCR0 saves the ymm / zmm state).
    case KernelIsa::kAvx2:
      __builtin_cpu_init();
      return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    case KernelIsa::kAvx512:
      __builtin_cpu_init();
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
             __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl") &&
             __builtin_cpu_supports("fma");
    case KernelIsa::kAvx512Bf16:
      return CpuHasIsa(KernelIsa::kAvx512) && __builtin_cpu_supports("avx512bf16");
#else
    default:
      return false;
#endif
  }
  return false;
}

KernelIsa BestCpuIsa() {
  if (CpuHasIsa(KernelIsa::kAvx512Bf16)) return KernelIsa::kAvx512Bf16;
  if (CpuHasIsa(KernelIsa::kAvx512)) return KernelIsa::kAvx512;
  if (CpuHasIsa(KernelIsa::kAvx2)) return KernelIsa::kAvx2;
  return KernelIsa::kPortable;
}

std::vector<KernelIsa> CpuIsas() {
  std::vector<KernelIsa> isas;
  for (int i = 0; i < kKernelIsaCount; ++i) {
    const auto isa = static_cast<KernelIsa>(i);
    if (Fp32Isa(isa) == isa && CpuHasIsa(isa)) isas.push_back(isa);
  }
  return isas;
}

std::vector<KernelIsa> CpuBf16Isas() {
  std::vector<KernelIsa> isas;
  for (int i = 0; i < kKernelIsaCount; ++i) {
    const auto isa = static_cast<KernelIsa>(i);
    if (IsaHasBf16(isa) && CpuHasIsa(isa)) isas.push_back(isa);
  }
  return isas;
}

bool ResolveKernelIsa(std::string_view value, KernelIsa best, KernelIsa* isa, std::string* error) {
  if (value.empty() || value == "auto") {
    *isa = best;
    return true;
  }
  for (int i = 0; i < kKernelIsaCount; ++i) {
    if (value != kNames[i]) continue;
    if (i > static_cast<int>(best)) {
      *error = "DFC_KERNELS=" + std::string(value) + ": this CPU lacks " + kNames[i] +
               " (its widest kernel set is " + kNames[static_cast<int>(best)] +
               "); unset DFC_KERNELS or set it to auto, or to one of:";
      for (int j = 0; j <= static_cast<int>(best); ++j) *error += std::string(" ") + kNames[j];
      return false;
    }
    *isa = static_cast<KernelIsa>(i);
    return true;
  }
  *error = "DFC_KERNELS=" + std::string(value) +
           " is not a kernel set: use auto, avx512_bf16, avx512, avx2 or portable";
  return false;
}

namespace {

// DFC_KERNELS resolved on this CPU (ResolveKernelIsa's contract).
bool ResolveEnvironment(KernelIsa* isa, std::string* error) {
  const char* value = std::getenv("DFC_KERNELS");
  return ResolveKernelIsa(value != nullptr ? value : "", BestCpuIsa(), isa, error);
}

}  // namespace

std::string CheckKernelsEnvironment() {
  KernelIsa isa;
  std::string error;
  return ResolveEnvironment(&isa, &error) ? "" : error;
}

KernelIsa ActiveIsa() {
  int active = g_active.load(std::memory_order_relaxed);
  if (active >= 0) return static_cast<KernelIsa>(active);
  KernelIsa isa;
  std::string error;
  if (!ResolveEnvironment(&isa, &error)) {
    std::fprintf(stderr, "dfc: %s\n", error.c_str());
    std::exit(2);
  }
  // Racing first calls resolve the same value; whichever store lands is the same set.
  g_active.store(static_cast<int>(isa), std::memory_order_relaxed);
  return isa;
}

void SetActiveIsa(KernelIsa isa) {
  DFC_CHECK(CpuHasIsa(isa)) << "this CPU lacks the " << KernelIsaName(isa) << " kernel set";
  g_active.store(static_cast<int>(isa), std::memory_order_relaxed);
}

}  // namespace dfc::nn
