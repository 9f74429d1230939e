#include "learner/checkpoint_numerics.h"

#include "common/nn/isa.h"

namespace dfc::learner {

void RecordNumerics(nn::MatmulPrecision requested, checkpoint::Checkpoint* ckpt) {
  ckpt->set_matmul_precision_requested(nn::MatmulPrecisionName(requested));
  ckpt->set_matmul_precision_effective(nn::MatmulPrecisionName(nn::EffectivePrecision(requested)));
  ckpt->set_kernel_set(nn::KernelIsaName(nn::ActiveIsa()));
}

std::string RecordedNumerics(const checkpoint::Checkpoint& ckpt) {
  const std::string set = ckpt.kernel_set().empty() ? "unrecorded set" : ckpt.kernel_set();
  const std::string precision =
      ckpt.matmul_precision_effective().empty() ? "fp32" : ckpt.matmul_precision_effective();
  return set + " / " + precision;
}

std::optional<std::string> NumericsMismatch(const checkpoint::Checkpoint& ckpt,
                                            nn::MatmulPrecision requested,
                                            const std::string& what) {
  const std::string here_set = nn::KernelIsaName(nn::ActiveIsa());
  const std::string here_precision = nn::MatmulPrecisionName(nn::EffectivePrecision(requested));
  const std::string then_precision =
      ckpt.matmul_precision_effective().empty() ? "fp32" : ckpt.matmul_precision_effective();
  const bool set_differs = !ckpt.kernel_set().empty() && ckpt.kernel_set() != here_set;
  if (!set_differs && then_precision == here_precision) return std::nullopt;
  return "warning: " + what + ": the checkpoint ran " + RecordedNumerics(ckpt) +
         ", this host runs " + nn::DescribePrecision(requested) +
         ": the run continues with other numerics (the state restores exactly; to keep them, "
         "resume on a host with the checkpoint's kernel set, or set DFC_KERNELS=" +
         (ckpt.kernel_set().empty() ? std::string("<set>") : ckpt.kernel_set()) +
         " where this CPU has it)";
}

}  // namespace dfc::learner
