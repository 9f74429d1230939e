// The kernel-set choice (common/nn/isa.h): DFC_KERNELS values resolved against CPUs of every
// width, the refusal messages, and that the chosen set is the one the GEMM, the element-wise
// passes and the FMA peak run.
#include "common/nn/isa.h"

#include <gtest/gtest.h>

#include <string>

#include "common/nn/gemm.h"
#include "common/perf/fma_peak.h"
#include "tests/support/isa_test.h"

namespace dfc::nn {
namespace {

TEST(IsaTest, AutoAndEmptyPickTheWidestSet) {
  for (const KernelIsa best : {KernelIsa::kPortable, KernelIsa::kAvx2, KernelIsa::kAvx512}) {
    for (const char* value : {"", "auto"}) {
      KernelIsa isa = KernelIsa::kPortable;
      std::string error;
      ASSERT_TRUE(ResolveKernelIsa(value, best, &isa, &error)) << error;
      EXPECT_EQ(isa, best);
    }
  }
}

TEST(IsaTest, ASetTheCpuHasIsTakenAndOneItLacksIsRefusedWithTheFix) {
  KernelIsa isa;
  std::string error;
  ASSERT_TRUE(ResolveKernelIsa("portable", KernelIsa::kAvx2, &isa, &error));
  EXPECT_EQ(isa, KernelIsa::kPortable);
  ASSERT_TRUE(ResolveKernelIsa("avx2", KernelIsa::kAvx2, &isa, &error));
  EXPECT_EQ(isa, KernelIsa::kAvx2);
  // An AVX2 machine asked for AVX-512: the message names the value, what the CPU has and the fix.
  EXPECT_FALSE(ResolveKernelIsa("avx512", KernelIsa::kAvx2, &isa, &error));
  EXPECT_NE(error.find("DFC_KERNELS=avx512"), std::string::npos) << error;
  EXPECT_NE(error.find("lacks avx512"), std::string::npos) << error;
  EXPECT_NE(error.find("widest kernel set is avx2"), std::string::npos) << error;
  EXPECT_NE(error.find("auto"), std::string::npos) << error;
  EXPECT_NE(error.find(" portable avx2"), std::string::npos) << error;
  EXPECT_FALSE(ResolveKernelIsa("avx2", KernelIsa::kPortable, &isa, &error));
  EXPECT_NE(error.find("lacks avx2"), std::string::npos) << error;
  EXPECT_FALSE(ResolveKernelIsa("sse9", KernelIsa::kAvx512, &isa, &error));
  EXPECT_NE(error.find("not a kernel set"), std::string::npos) << error;
}

TEST(IsaTest, TheCpuSetsStartWithPortableAndHoldTheActiveOne) {
  const auto isas = CpuIsas();
  ASSERT_FALSE(isas.empty());
  EXPECT_EQ(isas.front(), KernelIsa::kPortable);
  EXPECT_EQ(isas.back(), BestCpuIsa());
  bool active_listed = false;
  for (const KernelIsa isa : isas) active_listed |= isa == ActiveIsa();
  EXPECT_TRUE(active_listed);
}

TEST(IsaTest, TheActiveSetRunsTheGemmAndThePeak) {
  for (const KernelIsa isa : CpuIsas()) {
    testing::ScopedIsa scoped(isa);
    EXPECT_EQ(SgemmKernelName().rfind(KernelIsaName(isa), 0), 0u) << SgemmKernelName();
    EXPECT_EQ(perf::MeasureFmaPeak(1, 1).isa, KernelIsaName(isa));
  }
}

}  // namespace
}  // namespace dfc::nn
