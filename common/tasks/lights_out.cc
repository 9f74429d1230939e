#include "common/tasks/lights_out.h"

#include <bit>
#include <cstdint>
#include <utility>

#include "common/check.h"

namespace dfc::tasks {
namespace {

// A row of the augmented system as bits: bit j = coefficient of press j, bit n = right side.
// 16 buttons + 1 fit one word.
using Row = std::uint32_t;
constexpr int kMaxCells = 16;

}  // namespace

void ToggleLightsOut(int rows, int cols, int index, std::int64_t* states) {
  DFC_CHECK(index >= 0 && index < rows * cols) << "button " << index << " of " << rows * cols;
  const int r = index / cols, c = index % cols;
  constexpr int kDr[5] = {0, 1, -1, 0, 0};
  constexpr int kDc[5] = {0, 0, 0, 1, -1};
  for (int k = 0; k < 5; ++k) {
    const int nr = r + kDr[k], nc = c + kDc[k];
    if (nr < 0 || nr >= rows || nc < 0 || nc >= cols) continue;
    std::int64_t& s = states[nr * cols + nc];
    s = 1 - s;
  }
}

std::optional<std::vector<int>> SolveLightsOut(int rows, int cols,
                                               const std::vector<std::int64_t>& init,
                                               const std::vector<std::int64_t>& goal) {
  const int n = rows * cols;
  DFC_CHECK(rows >= 1 && cols >= 1 && n <= kMaxCells) << "grid " << rows << "x" << cols;
  DFC_CHECK(static_cast<int>(init.size()) == n && static_cast<int>(goal.size()) == n)
      << "init / goal need " << n << " states";
  // Cell i flips under press j iff j is i or a neighbour of i (the rule is symmetric), so row i
  // of the system is press i's toggle pattern; its right side is init[i] != goal[i].
  std::vector<Row> a(n, 0);
  for (int j = 0; j < n; ++j) {
    std::int64_t pattern[kMaxCells] = {};
    ToggleLightsOut(rows, cols, j, pattern);
    for (int i = 0; i < n; ++i) a[i] |= static_cast<Row>(pattern[i]) << j;
  }
  for (int i = 0; i < n; ++i) a[i] |= static_cast<Row>((init[i] != 0) != (goal[i] != 0)) << n;

  // Gauss-Jordan elimination; pivot_of[col] = the row holding that pivot, or -1 (a free press).
  std::vector<int> pivot_of(n, -1);
  int rank = 0;
  for (int col = 0; col < n && rank < n; ++col) {
    int p = rank;
    while (p < n && !((a[p] >> col) & 1)) ++p;
    if (p == n) continue;
    std::swap(a[p], a[rank]);
    for (int i = 0; i < n; ++i) {
      if (i != rank && ((a[i] >> col) & 1)) a[i] ^= a[rank];
    }
    pivot_of[col] = rank++;
  }
  for (int i = rank; i < n; ++i) {
    if ((a[i] >> n) & 1) return std::nullopt;  // 0 = 1: the goal is unreachable from init
  }

  // Every choice of the free presses gives one solution; keep the one with the fewest presses
  // (at most 2^4 choices on 4 x 4, one on 3 x 3).
  std::vector<int> free_cols;
  for (int col = 0; col < n; ++col) {
    if (pivot_of[col] < 0) free_cols.push_back(col);
  }
  Row best = 0;
  int best_count = n + 1;
  for (Row choice = 0; choice < (Row{1} << free_cols.size()); ++choice) {
    Row x = 0;
    for (std::size_t k = 0; k < free_cols.size(); ++k) {
      if ((choice >> k) & 1) x |= Row{1} << free_cols[k];
    }
    for (int col = 0; col < n; ++col) {
      if (pivot_of[col] < 0) continue;
      const Row row = a[pivot_of[col]];
      // x_col = rhs + sum of the row's free coefficients times their chosen values.
      Row v = (row >> n) & 1;
      for (int f : free_cols) v ^= ((row >> f) & 1) & ((x >> f) & 1);
      x |= v << col;
    }
    const int count = std::popcount(x);
    if (count < best_count) best_count = count, best = x;
  }
  std::vector<int> presses;
  for (int j = 0; j < n; ++j) {
    if ((best >> j) & 1) presses.push_back(j);
  }
  return presses;
}

}  // namespace dfc::tasks
