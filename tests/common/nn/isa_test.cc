// The kernel-set choice (common/nn/isa.h): DFC_KERNELS values resolved against CPUs of every
// width, the refusal messages, and that the chosen set is the one the GEMM, the element-wise
// passes and the FMA peak run; avx512_bf16 runs the avx512 set's float32 kernels and adds bf16.
#include "common/nn/isa.h"

#include <gtest/gtest.h>

#include <string>

#include "common/nn/gelu_tail.h"
#include "common/nn/gemm.h"
#include "common/nn/gemm_bf16.h"
#include "common/nn/gemm_kernels.h"
#include "common/nn/matmul_precision.h"
#include "common/perf/fma_peak.h"
#include "tests/support/isa_test.h"

namespace dfc::nn {
namespace {

TEST(IsaTest, AutoAndEmptyPickTheWidestSet) {
  for (const KernelIsa best :
       {KernelIsa::kPortable, KernelIsa::kAvx2, KernelIsa::kAvx512, KernelIsa::kAvx512Bf16}) {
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
  EXPECT_NE(error.find("avx512_bf16"), std::string::npos) << error;
  // A bf16 CPU takes avx512 (then without bf16) and avx512_bf16; an avx512 one refuses the latter.
  ASSERT_TRUE(ResolveKernelIsa("avx512", KernelIsa::kAvx512Bf16, &isa, &error));
  EXPECT_EQ(isa, KernelIsa::kAvx512);
  ASSERT_TRUE(ResolveKernelIsa("avx512_bf16", KernelIsa::kAvx512Bf16, &isa, &error));
  EXPECT_EQ(isa, KernelIsa::kAvx512Bf16);
  EXPECT_FALSE(ResolveKernelIsa("avx512_bf16", KernelIsa::kAvx512, &isa, &error));
  EXPECT_NE(error.find("lacks avx512_bf16"), std::string::npos) << error;
  EXPECT_NE(error.find(" portable avx2 avx512"), std::string::npos) << error;
}

TEST(IsaTest, Avx512Bf16RunsTheAvx512Float32KernelsAndAddsBf16) {
  EXPECT_STREQ(KernelIsaName(KernelIsa::kAvx512Bf16), "avx512_bf16");
  EXPECT_EQ(Fp32Isa(KernelIsa::kAvx512Bf16), KernelIsa::kAvx512);
  for (const KernelIsa isa : {KernelIsa::kPortable, KernelIsa::kAvx2, KernelIsa::kAvx512}) {
    EXPECT_EQ(Fp32Isa(isa), isa);
    EXPECT_FALSE(IsaHasBf16(isa));
  }
  EXPECT_TRUE(IsaHasBf16(KernelIsa::kAvx512Bf16));
  // The very same tables, not copies that could drift: fp32 results are bit-identical.
  EXPECT_EQ(&gemm_internal::KernelsFor(KernelIsa::kAvx512Bf16),
            &gemm_internal::KernelsFor(KernelIsa::kAvx512));
  EXPECT_EQ(&gelu_tail_internal::TailKernelsFor(KernelIsa::kAvx512Bf16),
            &gelu_tail_internal::TailKernelsFor(KernelIsa::kAvx512));
}

TEST(IsaTest, TheCpuSetsStartWithPortableAndHoldTheActiveOne) {
  const auto isas = CpuIsas();
  ASSERT_FALSE(isas.empty());
  EXPECT_EQ(isas.front(), KernelIsa::kPortable);
  EXPECT_EQ(isas.back(), Fp32Isa(BestCpuIsa()));
  bool active_listed = false;
  for (const KernelIsa isa : isas) {
    active_listed |= isa == Fp32Isa(ActiveIsa());
    EXPECT_EQ(Fp32Isa(isa), isa) << KernelIsaName(isa) << ": its float32 kernels run twice";
  }
  EXPECT_TRUE(active_listed);
  // The bf16 list: exactly the sets with bf16 dot products this CPU has.
  const auto bf16 = CpuBf16Isas();
  EXPECT_EQ(bf16.empty(), !CpuHasIsa(KernelIsa::kAvx512Bf16));
  for (const KernelIsa isa : bf16) {
    EXPECT_TRUE(IsaHasBf16(isa) && CpuHasIsa(isa)) << KernelIsaName(isa);
  }
  if (CpuHasIsa(KernelIsa::kAvx512Bf16)) {
    EXPECT_EQ(BestCpuIsa(), KernelIsa::kAvx512Bf16);
  }
}

TEST(IsaTest, TheActiveSetRunsTheGemmAndThePeak) {
  std::vector<KernelIsa> isas = CpuIsas();
  for (const KernelIsa isa : CpuBf16Isas()) isas.push_back(isa);
  for (const KernelIsa isa : isas) {
    testing::ScopedIsa scoped(isa);
    const char* fp32 = KernelIsaName(Fp32Isa(isa));
    EXPECT_EQ(SgemmKernelName().rfind(std::string(fp32) + " ", 0), 0u) << SgemmKernelName();
    EXPECT_EQ(perf::MeasureFmaPeak(1, 1).isa, fp32);
    // The bf16 GEMM runs natively exactly on a bf16 set (the emulation switch off).
    EXPECT_EQ(Bf16Available(), IsaHasBf16(isa)) << KernelIsaName(isa);
    if (IsaHasBf16(isa)) {
      EXPECT_EQ(Bf16KernelName().rfind(std::string(KernelIsaName(isa)) + " ", 0), 0u)
          << Bf16KernelName();
    }
  }
}

}  // namespace
}  // namespace dfc::nn
