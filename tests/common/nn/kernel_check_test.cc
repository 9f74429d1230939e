// RunKernelChecks (common/nn/kernel_check.h), what `dfc selftest kernels` reports: every check
// passes on each kernel set this CPU has, covers the GEMM's four transpose combinations and both
// MLP backward paths, and a NaN fails a check (so a kernel that writes garbage cannot pass).
#include "common/nn/kernel_check.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "tests/support/isa_test.h"

namespace dfc::nn {
namespace {

class KernelCheckTest : public testing::IsaTest {};
DFC_ISA_TEST_SUITE(KernelCheckTest);

TEST_P(KernelCheckTest, EveryCheckPassesOnThisSet) {
  const auto checks = RunKernelChecks();
  ASSERT_EQ(checks.size(), 12u);  // 4 GEMM transposes, 2 MLPs x 4
  int gemm = 0, layered = 0, fused = 0;
  for (const KernelCheck& c : checks) {
    EXPECT_TRUE(c.ok()) << c.name << ": " << c.error << " of tolerance";
    EXPECT_GT(c.entries, 0) << c.name;
    if (c.name.rfind("gemm ", 0) == 0) ++gemm;
    if (c.name.find("layered backward") != std::string::npos) ++layered;
    if (c.name.find("fused backward") != std::string::npos) ++fused;
  }
  EXPECT_EQ(gemm, 4);
  EXPECT_EQ(layered, 2);
  EXPECT_EQ(fused, 2);
}

// On a set with bf16 dot products the four bf16 GEMM checks follow the float GEMM ones, and pass;
// on its float32 twin (avx512) they are absent.
TEST(KernelCheck, TheBf16SetAlsoChecksTheBf16Gemm) {
  if (CpuBf16Isas().empty()) GTEST_SKIP() << "this CPU has no AVX512_BF16";
  for (const KernelIsa isa : {CpuBf16Isas().front(), Fp32Isa(CpuBf16Isas().front())}) {
    testing::ScopedIsa scoped(isa);
    const auto checks = RunKernelChecks();
    int bf16 = 0;
    for (const KernelCheck& c : checks) {
      EXPECT_TRUE(c.ok()) << c.name << ": " << c.error << " of tolerance";
      EXPECT_GT(c.entries, 0) << c.name;
      if (c.name.rfind("bf16 gemm ", 0) == 0) ++bf16;
    }
    EXPECT_EQ(bf16, IsaHasBf16(isa) ? 4 : 0) << KernelIsaName(isa);
    EXPECT_EQ(checks.size(), IsaHasBf16(isa) ? 16u : 12u) << KernelIsaName(isa);
  }
}

TEST(KernelCheck, ANanErrorFails) {
  EXPECT_TRUE((KernelCheck{"x", 1.0, 1}).ok());
  EXPECT_FALSE((KernelCheck{"x", 1.01, 1}).ok());
  EXPECT_FALSE((KernelCheck{"x", std::nan(""), 1}).ok());
}

// The worst ratio wins, and a NaN (a kernel that read C under beta 0, say) sticks whatever follows.
TEST(KernelCheck, WorstErrorKeepsTheMaximumAndANan) {
  WorstError worst;
  worst.Add(1.0, 1.5, 1.0);
  worst.Add(1.0, 1.1, 0.5);
  const KernelCheck before = worst.Result("a");
  EXPECT_DOUBLE_EQ(before.error, 0.5);
  EXPECT_EQ(before.entries, 2);
  EXPECT_TRUE(before.ok());
  worst.Add(std::nan(""), 1.0, 1.0);
  worst.Add(3.0, 1.0, 1.0);
  worst.Add(1.0, 1.0, 1.0);
  const KernelCheck after = worst.Result("b");
  EXPECT_TRUE(std::isnan(after.error));
  EXPECT_FALSE(after.ok());
  EXPECT_EQ(after.entries, 5);
}

}  // namespace
}  // namespace dfc::nn
