#include "common/nn/precision_notice.h"

#include <atomic>
#include <cstdlib>

#include "common/nn/isa.h"

namespace dfc::nn {
namespace {

std::atomic<bool> g_given{false};

}  // namespace

std::string PrecisionFallbackText() {
  const char* set = KernelIsaName(ActiveIsa());
  const char* forced = std::getenv("DFC_KERNELS");
  std::string fix = "run on a CPU with AVX512_BF16";
  if (forced != nullptr && *forced != '\0') {
    fix += ", or unset DFC_KERNELS (now " + std::string(forced) + ")";
  }
  return std::string("matmul_precision: bf16_inference requested, but the kernel set ") + set +
         " has no bf16 dot products: the gradient-free passes run fp32 (" + fix + ")";
}

std::optional<std::string> TakePrecisionFallbackNotice(MatmulPrecision requested) {
  if (EffectivePrecision(requested) == requested) return std::nullopt;
  if (g_given.exchange(true)) return std::nullopt;
  return PrecisionFallbackText();
}

}  // namespace dfc::nn
