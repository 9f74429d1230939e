// Test suites run once per kernel set this CPU has (common/nn/isa.h): an AVX-512 machine runs
// avx512, avx2 and portable, an AVX2 one avx2 and portable. A suite is a fixture deriving from
// IsaTest (or IsaTestWithParam<P> for a suite with parameters of its own), instantiated with
// DFC_ISA_TEST_SUITE(Suite) (or DFC_ISA_TEST_SUITE_WITH(Suite, generator)); its tests are TEST_P
// and see the set active (SetActiveIsa) for their whole body, named e.g. Isa/GemmTest.X/avx2.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <ostream>
#include <string>
#include <tuple>

#include "common/nn/isa.h"

namespace dfc::nn {
// gtest prints a KernelIsa parameter (ctest's test names) by its set's name.
inline void PrintTo(KernelIsa isa, std::ostream* os) { *os << KernelIsaName(isa); }
}  // namespace dfc::nn

namespace dfc::testing {

// Makes a set active for the scope's life, then restores the previous one.
class ScopedIsa {
 public:
  explicit ScopedIsa(nn::KernelIsa isa) : saved_(nn::ActiveIsa()) { nn::SetActiveIsa(isa); }
  ~ScopedIsa() { nn::SetActiveIsa(saved_); }
  ScopedIsa(const ScopedIsa&) = delete;
  ScopedIsa& operator=(const ScopedIsa&) = delete;

 private:
  nn::KernelIsa saved_;
};

class IsaTest : public ::testing::TestWithParam<nn::KernelIsa> {
 protected:
  void SetUp() override { scoped_ = std::make_unique<ScopedIsa>(GetParam()); }
  void TearDown() override { scoped_.reset(); }
  nn::KernelIsa isa() const { return GetParam(); }

 private:
  std::unique_ptr<ScopedIsa> scoped_;
};

template <typename P>
class IsaTestWithParam : public ::testing::TestWithParam<std::tuple<nn::KernelIsa, P>> {
 protected:
  void SetUp() override { scoped_ = std::make_unique<ScopedIsa>(isa()); }
  void TearDown() override { scoped_.reset(); }
  nn::KernelIsa isa() const { return std::get<0>(this->GetParam()); }
  const P& param() const { return std::get<1>(this->GetParam()); }

 private:
  std::unique_ptr<ScopedIsa> scoped_;
};

inline std::string IsaName(const ::testing::TestParamInfo<nn::KernelIsa>& info) {
  return nn::KernelIsaName(info.param);
}

template <typename P>
std::string IsaAndParamName(const ::testing::TestParamInfo<std::tuple<nn::KernelIsa, P>>& info) {
  return std::string(nn::KernelIsaName(std::get<0>(info.param))) + "_" +
         ::testing::PrintToString(std::get<1>(info.param));
}

}  // namespace dfc::testing

#define DFC_ISA_TEST_SUITE(Suite)                                                 \
  INSTANTIATE_TEST_SUITE_P(Isa, Suite, ::testing::ValuesIn(::dfc::nn::CpuIsas()), \
                           ::dfc::testing::IsaName)

#define DFC_ISA_TEST_SUITE_WITH(Suite, P, generator)                                        \
  INSTANTIATE_TEST_SUITE_P(                                                                 \
      Isa, Suite, ::testing::Combine(::testing::ValuesIn(::dfc::nn::CpuIsas()), generator), \
      ::dfc::testing::IsaAndParamName<P>)
