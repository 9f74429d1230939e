// One level of Strassen's algorithm for the return ODE's hidden layers (Mlp::IntegrateEuler with
// MatmulAlgorithm::kStrassen): C = A B as seven half-size products instead of eight. With a row
// block A = [A11 A12; A21 A22] (row halves x column halves) and a kernel B = [B11 B12; B21 B22]:
//   M1 = (A11 + A22)(B11 + B22)   M2 = (A21 + A22) B11   M3 = A11 (B12 - B22)
//   M4 = A22 (B21 - B11)          M5 = (A11 + A12) B22   M6 = (A21 - A11)(B11 + B12)
//   M7 = (A12 - A22)(B21 + B22)
//   C11 = M1 + M4 - M5 + M7   C12 = M3 + M5   C21 = M2 + M4   C22 = M1 - M2 + M3 + M6
// This file packs the seven B combinations (once per call: B is a layer's kernel, the same for
// every block and Euler step). The sums of A and of the M's never get passes of their own: the
// element-wise pass that turns one layer's C into the next layer's input (StrassenTailRows,
// gelu_tail.h) reads the M's and writes the A operands directly, while both are in L2. (Separate
// passes, tried first, moved ~1.7 MB through L2 per 112-row block and layer and ate most of the
// eighth saved.)
//
// Accuracy: float throughout; the sums mix blocks, so a single product's rounding error is
// larger than the classical kernel's (112 x 512 x 512, unit-normal A, W ~ N(0, 1/512): max abs
// error against double 5.0e-6 against 3.6e-6, max |C| ~ 4), but over the whole return ODE it is
// lost in the rest (the paper-size field, 2,040 rows, K 10, against double: max error 3.2e-6,
// rms 9.7e-7 with Strassen; 4.2e-6 and 8.4e-7 classic; |x| up to 6.5). Row i's result depends on
// its partner row (i +- half), so the blocks must be cut independently of the thread count.
//
// Thread-safety: pure functions of their arguments.
#pragma once

#include <cstddef>

namespace dfc::nn {

// Whether IntegrateEuler's Strassen path may take hidden layers of this width (square kernels,
// halves in whole 16-float vectors, and wide enough to pay: the K = 10 ODE over 13,056 rows, 4
// hidden layers, one thread, measured 8.6 % faster at 512, 7.5 % at 384, 5.8 % at 256, 1.9 % at
// 128, the last within this VM's noise).
bool StrassenPays(int width);

// The A operands' order in a block (StrassenTailRows) and which one each product M1..M7 reads.
enum StrassenOperand {
  kA11,
  kA22,
  kA11PlusA22,
  kA21PlusA22,
  kA11PlusA12,
  kA21MinusA11,
  kA12MinusA22
};
inline constexpr int kStrassenOperandOf[7] = {kA11PlusA22, kA21PlusA22,  kA11,        kA22,
                                              kA11PlusA12, kA21MinusA11, kA12MinusA22};

// Floats of the seven packed combinations of a k x n B (k, n even): 7 SgemmPackedBSize(k/2, n/2)
// laid end to end; the q-th (M_{q+1}'s) starts at q * StrassenFormSize(k, n).
std::size_t StrassenFormSize(int k, int n);
std::size_t StrassenPackedBSize(int k, int n);
// Floats of StrassenPackB's scratch: one (k/2) x (n/2) combination.
std::size_t StrassenPackScratchSize(int k, int n);
// Packs the seven combinations of diag(row_scale) B (row_scale null: B itself); B is k x n
// row-major with leading dimension ldb. packed: StrassenPackedBSize floats, 64-byte aligned.
void StrassenPackB(int k, int n, const float* b, int ldb, const float* row_scale, float* packed,
                   float* scratch);

}  // namespace dfc::nn
