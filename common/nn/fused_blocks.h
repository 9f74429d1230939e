// Internal to the nn core's fused paths (Mlp::Forward, Infer and Backward for float,
// Mlp::IntegrateEuler): how rows are cut into blocks and spread over threads, and each thread's
// block buffers. Not part of the nn API.
#pragma once

#include <omp.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "common/aligned_buffer.h"
#include "common/nn/gemm.h"

namespace dfc::nn {

// Rows per fused block, in units of the GEMM's micro-tile height: the kernel set's
// SgemmBlockPanels() (even: thread-independent blocks are cut in pairs of tiles). AVX-512: 8 x 14
// = 112 rows of 512 floats is 224 KiB per activation buffer, so a block's input and output stay
// in L2 while a layer's packed kernel streams past from L3 (measured: 4 to 16 tiles within noise).
inline int FusedPanels() { return SgemmBlockPanels(); }

// One thread's block buffers, grow-only, so steady state never allocates. a, b: ping-pong
// activations; base: IntegrateEuler's conditioning share of the first layer; velocity: its field
// values; stats: per-row LayerNorm statistics (two layers' mean and rstd) and dot products;
// strassen: IntegrateEuler's Strassen operands and products (14 half-block quarters); a16: the
// bf16 paths' activations (a block's hidden layer rounded to bf16, the next bf16 GEMM's A). One
// bf16 buffer is enough: each layer's GEMM has read all of it before the element-wise pass
// overwrites it with the layer's output (the float GEMM output sits in a or b in between).
struct FusedBlockBuffers {
  AlignedBuffer<float> a, b, base, velocity, stats, strassen;
  AlignedBuffer<std::uint16_t> a16;
  template <typename E>
  static void Grow(AlignedBuffer<E>& buffer, std::size_t size) {
    if (buffer.size() < size) buffer = AlignedBuffer<E>(size);
  }
};
FusedBlockBuffers& ThreadFusedBuffers();  // the calling thread's (mlp.cc)

// IntegrateEuler's row statistics of one block, in its thread's stats buffer (5 x block_rows
// floats): LayerNorm's mean and rstd of the layer just computed and of the one before (ping-pong
// by layer parity), and the scalar output's dot products (every path: mlp_euler*.cc).
struct EulerStats {
  float* mean[2];
  float* rstd[2];
  float* dot;
};
inline EulerStats EulerStatsOf(FusedBlockBuffers& buf, std::size_t block_rows) {
  float* s = buf.stats.data();
  return {{s, s + block_rows}, {s + 2 * block_rows, s + 3 * block_rows}, s + 4 * block_rows};
}

// The output layer after a LayerNorm, folded (mlp_euler.cc): with the last hidden layer's mean
// and rstd, a scalar output from the pass's dot products, v = rstd (dot - mean c1[0]) + c1[1];
// a wider one in place over the GEMM's n x x_dim output, v = rstd (v - mean c1) + c2, c2 = c1 +
// x_dim. The classic and bf16 paths share it, so they fold alike.
inline void FoldScalarOutput(int n, const float* mean, const float* rstd, const float* dot,
                             const float* c1, float* v) {
  const float c2 = c1[1];
  for (int i = 0; i < n; ++i) v[i] = rstd[i] * (dot[i] - mean[i] * c1[0]) + c2;
}
inline void FoldOutputRows(int n, int x_dim, const float* mean, const float* rstd, const float* c1,
                           float* v) {
  const float* c2 = c1 + x_dim;
  for (int i = 0; i < n; ++i) {
    for (int d = 0; d < x_dim; ++d) {
      float& vi = v[static_cast<std::size_t>(i) * x_dim + d];
      vi = rstd[i] * (vi - mean[i] * c1[d]) + c2[d];
    }
  }
}

// run(blk) for blk in [0, blocks): over `threads` OpenMP threads with dynamic scheduling (a core
// that goes missing for a while, as on this VM, leaves its blocks to the other), or on this thread.
// Every thread first calls reserve(), whether or not it gets a block.
template <typename Reserve, typename Run>
void RunBlocks(int blocks, int threads, Reserve& reserve, const Run& run) {
  if (threads > 1 && blocks > 1) {
#pragma omp parallel num_threads(threads)
    {
      reserve();
#pragma omp for schedule(dynamic, 1)
      for (int blk = 0; blk < blocks; ++blk) run(blk);
    }
  } else {
    reserve();
    for (int blk = 0; blk < blocks; ++blk) run(blk);
  }
}

// The threads a block loop of `flops` gets: one inside a parallel region, and below ~1 MFLOP,
// where a parallel region costs more than a second core gains (as in Sgemm).
inline int BlockThreads(double flops) {
  return omp_in_parallel() || flops < 1.0e6 ? 1 : omp_get_max_threads();
}

// Splits rows into blocks of whole micro-tiles (at most FusedPanels() each) and calls
// block(r0, n) for each, through RunBlocks (so reserve() in every thread first: no later call
// allocates). Inside a parallel region it runs on the calling thread. The block count is a
// multiple of the thread count, so every thread gets the same number of rows (to a panel). With
// thread_independent (IntegrateEuler's Strassen path, where a row's result depends on the other
// rows of its block): blocks of whole pairs of micro-tiles, so that their halves are whole tiles
// too, and an even count whatever the thread count (balanced on two cores). row_unit: the
// micro-tile height blocks are cut in (0: SgemmRowUnit(); the bf16 paths pass Bf16RowUnit()).
template <typename Reserve, typename Block>
void ForEachFusedBlock(int rows, double flops, Reserve&& reserve, Block&& block,
                       bool thread_independent = false, int row_unit = 0) {
  const int unit = (row_unit > 0 ? row_unit : SgemmRowUnit()) * (thread_independent ? 2 : 1);
  const int per_block = thread_independent ? FusedPanels() / 2 : FusedPanels();
  const int panels = (rows + unit - 1) / unit;
  const int threads = BlockThreads(flops);
  int blocks = (panels + per_block - 1) / per_block;
  if (thread_independent) {
    blocks = std::min(panels, (blocks + 1) / 2 * 2);
  } else if (threads > 1) {
    blocks = std::min(panels, (std::max(blocks, threads) + threads - 1) / threads * threads);
  }
  RunBlocks(blocks, threads, reserve, [&](int blk) {
    const int p0 = static_cast<int>(static_cast<long>(panels) * blk / blocks);
    const int p1 = static_cast<int>(static_cast<long>(panels) * (blk + 1) / blocks);
    const int r0 = p0 * unit, r1 = std::min(rows, p1 * unit);
    if (r1 > r0) block(r0, r1 - r0);
  });
}

// The thread-independent partition, for passes that reduce over rows (Mlp::Backward's bias and
// LayerNorm gradients): blocks of exactly FusedPanels() micro-tiles (the last may be short), their
// number a function of rows alone, so per-block partial sums added in block order give the same
// bits for any thread count. block(blk, r0, n) for each, dynamic scheduling, reserve() as above.
inline int FixedBlockCount(int rows) {
  const int unit = SgemmRowUnit() * FusedPanels();
  return (rows + unit - 1) / unit;
}

template <typename Reserve, typename Block>
void ForEachFixedBlock(int rows, double flops, Reserve&& reserve, Block&& block) {
  const int unit = SgemmRowUnit() * FusedPanels();
  const int blocks = FixedBlockCount(rows);
  RunBlocks(blocks, BlockThreads(flops), reserve, [&](int blk) {
    const int r0 = blk * unit;
    block(blk, r0, std::min(unit, rows - r0));
  });
}

}  // namespace dfc::nn
