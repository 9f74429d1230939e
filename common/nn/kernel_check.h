// The active kernel set (isa.h) checked against the double-precision reference at small shapes:
// Sgemm against GemmReference<double> for every transpose combination, and a float Mlp's forward,
// one-row inference and backward (layered and fused) against the same Mlp<double>; on a set with
// bf16 dot products (avx512_bf16) also SgemmBf16 for every transpose against the double product,
// to gemm_bf16.h's bound. What `dfc
// selftest kernels` runs: cheap enough (a few million multiply-adds) to run under an emulated CPU
// in seconds, which is how the ctest IsaQemu.* proves that one binary runs on an AVX2-only host
// and on one with neither AVX2 nor FMA (docs/performance.md, "Kernel sets").
//
// Each check's error is the worst over its entries of |float - double| / tolerance, the tolerances
// those of the nn tests (tests/common/nn/gemm_test.cc, mlp_test.cc): a check passes when its error
// is at most 1. Fixed seeds: the same numbers on every run of one set.
//
// Thread-safety: RunKernelChecks uses the nn core's OpenMP threads; one call at a time.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "common/nn/mlp.h"

namespace dfc::nn {

struct KernelCheck {
  std::string name;  // e.g. "mlp 20 -> [48, 40] -> 16, 1030 rows: fused backward, input gradient"
  double error = 0;  // worst |float - double| over the tolerance (NaN when the float is NaN)
  int entries = 0;   // values compared
  bool ok() const { return error <= 1.0; }  // false for NaN
};

// The worst |got - want| / tolerance over the values added; a NaN sticks (a check that met one
// fails, whatever came after).
class WorstError {
 public:
  void Add(double got, double want, double tolerance);
  KernelCheck Result(std::string name) const { return {std::move(name), error_, entries_}; }

 private:
  double error_ = 0;
  int entries_ = 0;
};

// The parameter blocks of a float and a double Mlp of one spec as {float offset, double offset,
// size}, layer by layer (kernel, bias, LayerNorm scale and bias; then the output layer): the two
// layouts pad blocks to different alignments, so their parameters and gradients are compared
// block by block. The nn tests use it too.
std::vector<std::array<std::size_t, 3>> MatchingParamBlocks(const MlpSpec& spec,
                                                            const Mlp<float>& mf,
                                                            const Mlp<double>& md);

// Runs every check on the active kernel set, in a fixed order.
std::vector<KernelCheck> RunKernelChecks();

}  // namespace dfc::nn
