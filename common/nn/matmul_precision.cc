#include "common/nn/matmul_precision.h"

#include <atomic>

#include "common/nn/isa.h"

namespace dfc::nn {
namespace {

std::atomic<bool> g_emulation{false};

// Whether the active kernel set has bf16 dot products of its own.
bool NativeBf16() { return IsaHasBf16(ActiveIsa()); }

}  // namespace

const char* MatmulPrecisionName(MatmulPrecision precision) {
  return precision == MatmulPrecision::kBf16Inference ? "bf16_inference" : "fp32";
}

bool ParseMatmulPrecision(std::string_view name, MatmulPrecision* precision) {
  if (name == "fp32") {
    *precision = MatmulPrecision::kFp32;
    return true;
  }
  if (name == "bf16_inference") {
    *precision = MatmulPrecision::kBf16Inference;
    return true;
  }
  return false;
}

bool Bf16Emulated() { return g_emulation.load(std::memory_order_relaxed) || !NativeBf16(); }

bool Bf16Available() { return g_emulation.load(std::memory_order_relaxed) || NativeBf16(); }

MatmulPrecision EffectivePrecision(MatmulPrecision requested) {
  return requested == MatmulPrecision::kBf16Inference && Bf16Available()
             ? MatmulPrecision::kBf16Inference
             : MatmulPrecision::kFp32;
}

std::string DescribePrecision(MatmulPrecision requested) {
  const char* set = KernelIsaName(ActiveIsa());
  const MatmulPrecision effective = EffectivePrecision(requested);
  std::string text = std::string(set) + " / " + MatmulPrecisionName(effective);
  if (effective == MatmulPrecision::kBf16Inference && Bf16Emulated()) text += " (emulated)";
  if (effective != requested) {
    text += std::string(" (") + MatmulPrecisionName(requested) + " requested; " + set +
            " has no bf16 dot products: fp32 runs)";
  }
  return text;
}

void SetBf16Emulation(bool on) { g_emulation.store(on, std::memory_order_relaxed); }

}  // namespace dfc::nn
