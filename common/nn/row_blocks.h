// Row-block helpers: the element-wise and per-row passes of the nn core run over fixed blocks of
// kRowBlock rows, spread over OpenMP threads. Reductions over rows (bias and LayerNorm parameter
// gradients) first sum inside each block into that block's partial row, then add the partial rows
// in block order. The block size does not depend on the thread count, so those sums — and the whole
// forward / backward — are bitwise identical for any number of threads.
#pragma once

#include <cstring>

#include "common/parallel.h"

namespace dfc::nn {

inline constexpr int kRowBlock = 32;

inline int RowBlockCount(int rows) { return (rows + kRowBlock - 1) / kRowBlock; }

// Calls fn(block, begin, end) for every block of rows, in parallel when there is more than one.
template <typename Fn>
inline void ForEachRowBlock(int rows, Fn&& fn) {
  dfc::MaybeParallelFor(RowBlockCount(rows), true, [&](long blk) {
    const int begin = static_cast<int>(blk) * kRowBlock;
    const int end = begin + kRowBlock < rows ? begin + kRowBlock : rows;
    fn(static_cast<int>(blk), begin, end);
  });
}

// out[j] += sum over blocks b (in order) of partials[b * stride + j], for j < cols.
template <typename T>
inline void AddPartials(const T* partials, int blocks, int cols, long stride, T* out) {
  constexpr int kChunk = 64;
  const int chunks = (cols + kChunk - 1) / kChunk;
  dfc::MaybeParallelFor(chunks, blocks > 8, [&](long c) {
    const int j0 = static_cast<int>(c) * kChunk;
    const int j1 = j0 + kChunk < cols ? j0 + kChunk : cols;
    T acc[kChunk] = {};
    for (int b = 0; b < blocks; ++b) {
      const T* row = partials + b * stride;
      for (int j = j0; j < j1; ++j) acc[j - j0] += row[j];
    }
    for (int j = j0; j < j1; ++j) out[j] += acc[j - j0];
  });
}

// out[j] += sum_i m[i * ld + j]: column sums of a rows x cols matrix, through block partials
// (partials must hold RowBlockCount(rows) * cols values).
template <typename T>
inline void AccumulateColumnSums(const T* m, int rows, int cols, long ld, T* partials, T* out) {
  ForEachRowBlock(rows, [&](int blk, int begin, int end) {
    T* part = partials + static_cast<long>(blk) * cols;
    std::memset(static_cast<void*>(part), 0, sizeof(T) * cols);
    for (int i = begin; i < end; ++i) {
      const T* row = m + i * ld;
      for (int j = 0; j < cols; ++j) part[j] += row[j];
    }
  });
  AddPartials(partials, RowBlockCount(rows), cols, cols, out);
}

}  // namespace dfc::nn
