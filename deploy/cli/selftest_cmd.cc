#include "deploy/cli/selftest_cmd.h"

#include <omp.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "common/nn/gemm.h"
#include "common/nn/isa.h"
#include "common/nn/kernel_check.h"
#include "deploy/cli/command.h"

namespace dfc::deploy {
namespace {

int RunKernels() {
  const nn::KernelIsa isa = nn::ActiveIsa();
  const char* env = std::getenv("DFC_KERNELS");
  const std::string how = env == nullptr || std::string(env).empty() || std::string(env) == "auto"
                              ? "auto: the widest this CPU has"
                              : "DFC_KERNELS=" + std::string(env) + "; this CPU's widest is " +
                                    nn::KernelIsaName(nn::BestCpuIsa());
  const int threads = omp_get_max_threads();
  std::printf("dfc selftest kernels: kernel set %s (%s), GEMM kernel %s, %d thread%s\n",
              nn::KernelIsaName(isa), how.c_str(), nn::SgemmKernelName().c_str(), threads,
              threads == 1 ? "" : "s");
  int failed = 0;
  const auto checks = nn::RunKernelChecks();
  for (const nn::KernelCheck& c : checks) {
    if (!c.ok()) ++failed;
    std::printf("  %-6s %7.3f of tolerance, %7d values  %s\n", c.ok() ? "ok" : "FAILED", c.error,
                c.entries, c.name.c_str());
  }
  if (failed > 0) {
    std::fflush(stdout);
    return Fail("selftest kernels",
                std::to_string(failed) + " of " + std::to_string(checks.size()) +
                    " checks FAILED on kernel set " + nn::KernelIsaName(isa) +
                    ": its results disagree with the double-precision reference. Report it with "
                    "this output; meanwhile run with a narrower set (DFC_KERNELS=portable)");
  }
  std::printf("dfc selftest kernels: all %zu checks passed on kernel set %s\n", checks.size(),
              nn::KernelIsaName(isa));
  return 0;
}

}  // namespace

void AddSelftestCommands(CLI::App& app) {
  CLI::App* selftest =
      app.add_subcommand("selftest", "Quick checks of this binary on this machine");
  selftest->require_subcommand(1);
  CLI::App* kernels = selftest->add_subcommand(
      "kernels",
      "Print the kernel set this CPU runs (DFC_KERNELS=auto|avx512_bf16|avx512|avx2|portable, "
      "default auto: "
      "the widest the CPU has) and its GEMM kernel, and check the set against the double-precision "
      "reference at small shapes: Sgemm for every transpose (on avx512_bf16 the bf16 GEMM too, to "
      "its rounding bound), an MLP's forward, one-row inference and backward (layered and fused). "
      "Under a second; a few under an emulated CPU. Exit 0 when "
      "every check passes, 1 when one fails, 2 when DFC_KERNELS names a set this CPU lacks");
  OnRun(kernels, [] { return RunKernels(); });
}

}  // namespace dfc::deploy
