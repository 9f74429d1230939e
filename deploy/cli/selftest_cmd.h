// `dfc selftest kernels`: which kernel set this process runs (common/nn/isa.h) and whether it
// agrees with the double-precision reference at small shapes (common/nn/kernel_check.h). Quick on
// any CPU, emulated ones included: the ctest IsaQemu.* runs it under qemu-user's Haswell (AVX2
// only) and qemu64 (neither AVX2 nor FMA) CPUs.
//
// Output: a first line "dfc selftest kernels: kernel set SET (HOW), GEMM kernel KERNEL, N
// thread(s)", then one line per check, "ok" or "FAILED", its error over its tolerance and its
// name, then a summary line. Exit codes: 0 every check passed, 1 one failed, 2 DFC_KERNELS names
// a set this CPU lacks (refused before any command runs, as for every dfc command).
#pragma once

#include <CLI/CLI.hpp>

namespace dfc::deploy {

void AddSelftestCommands(CLI::App& app);

}  // namespace dfc::deploy
