// TraceParts: what an agent shows of itself for a step trace (learner/step_trace.h): each network
// with its Adam and EMA target, by the names tests/reference/README.md gives them, and the random
// draws of the last TrainStep, copied out of the agent's buffers.
//
// Filled by each agent's AppendTrace after a TrainStep; a diagnostic path, so it allocates freely.
// The network pointers stay valid while the agent lives. Not thread-safe (reads the agent).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/nn/adam.h"
#include "common/nn/mlp.h"

namespace dfc::learner {

template <typename T>
struct TraceNet {
  std::string name;              // "critic0", "flow_critic", "bc_flow", ...
  nn::Mlp<T>* net = nullptr;     // the online network
  nn::Adam<T>* adam = nullptr;   // its optimizer
  nn::Mlp<T>* target = nullptr;  // its EMA copy ("<name>_target" in the trace), or null
};

template <typename T>
struct TraceDraw {
  std::string name;                 // "next_eps", "xi_tilde", ...
  std::vector<std::int64_t> shape;  // e.g. {B, A}
  std::vector<T> values;            // C order
};

template <typename T>
struct TraceParts {
  std::vector<TraceNet<T>> nets;
  std::vector<TraceDraw<T>> draws;
};

// Column `col` of rows [0, rows) of a row-major buffer of width `width`: the draws that live
// inside a network's input rows (a flow time, a noise input).
template <typename T>
TraceDraw<T> ColumnDraw(std::string name, const T* rows_data, long rows, int width, int col,
                        std::vector<std::int64_t> shape) {
  TraceDraw<T> d{std::move(name), std::move(shape), {}};
  d.values.resize(static_cast<std::size_t>(rows));
  for (long r = 0; r < rows; ++r) d.values[r] = rows_data[r * width + col];
  return d;
}

// Columns [col, col + n) of rows [0, rows): a draw of n values per row, shape {rows, n}.
template <typename T>
TraceDraw<T> ColumnsDraw(std::string name, const T* rows_data, long rows, int width, int col,
                         int n) {
  TraceDraw<T> d{std::move(name), {rows, n}, {}};
  d.values.resize(static_cast<std::size_t>(rows) * n);
  for (long r = 0; r < rows; ++r) {
    for (int j = 0; j < n; ++j) d.values[r * n + j] = rows_data[r * width + col + j];
  }
  return d;
}

// A whole contiguous buffer.
template <typename T>
TraceDraw<T> BufferDraw(std::string name, const T* data, std::vector<std::int64_t> shape) {
  std::int64_t n = 1;
  for (std::int64_t s : shape) n *= s;
  return {std::move(name), std::move(shape), std::vector<T>(data, data + n)};
}

}  // namespace dfc::learner
