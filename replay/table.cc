#include "replay/table.h"

#include <algorithm>
#include <cstring>
#include <string>

namespace dfc::replay {
namespace {

// Uniform integer in [0, n) without modulo bias worth speaking of (Lemire's multiply-high).
__extension__ typedef unsigned __int128 Uint128;  // GCC/Clang built-in; __extension__ for -pedantic
inline std::int64_t UniformIndex(Rng& rng, std::int64_t n) {
  return static_cast<std::int64_t>(
      (static_cast<Uint128>(rng.Next()) * static_cast<std::uint64_t>(n)) >> 64);
}

}  // namespace

ReplayTable::ReplayTable(TableSpec spec) : spec_(spec) {
  DFC_CHECK(spec_.capacity > 0 && spec_.obs_dim > 0 && spec_.action_dim > 0)
      << "replay table needs a positive capacity and dims";
  const ColumnDims dims{.obs = static_cast<std::size_t>(spec_.obs_dim),
                        .action = static_cast<std::size_t>(spec_.action_dim),
                        .qpos = static_cast<std::size_t>(spec_.qpos_dim),
                        .qvel = static_cast<std::size_t>(spec_.qvel_dim)};
#define DFC_COLUMN_WIDTH(name, width) widths_[Index(ColumnId::name)] = static_cast<int>(dims.width);
  DFC_STORED_COLUMNS(DFC_COLUMN_WIDTH)
#undef DFC_COLUMN_WIDTH
  for (int c = 0; c < kNumColumns; ++c) {
    columns_[c] = AlignedBuffer<float>(static_cast<std::size_t>(spec_.capacity) * ColumnWidth(c));
  }
}

std::int64_t ReplayTable::size() const {
  MutexLock lock(mu_);
  return size_;
}
std::int64_t ReplayTable::offline_rows() const {
  MutexLock lock(mu_);
  return offline_rows_;
}
std::int64_t ReplayTable::total_appended() const {
  MutexLock lock(mu_);
  return total_appended_;
}
std::int64_t ReplayTable::write_cursor() const {
  MutexLock lock(mu_);
  return cursor_;
}

Status ReplayTable::LoadOffline(const Dataset& d) {
  if (d.obs_dim != spec_.obs_dim || d.action_dim != spec_.action_dim) {
    return Status::Error(d.source + ": dataset dims (obs " + std::to_string(d.obs_dim) +
                         ", action " + std::to_string(d.action_dim) +
                         ") do not match the replay table (obs " + std::to_string(spec_.obs_dim) +
                         ", action " + std::to_string(spec_.action_dim) + ")");
  }
  if (d.size() > spec_.capacity) {
    return Status::Error(d.source + ": " + std::to_string(d.size()) +
                         " transitions do not fit the replay capacity of " +
                         std::to_string(spec_.capacity) + "; raise the capacity");
  }
  if ((spec_.qpos_dim > 0 && d.qpos_dim != spec_.qpos_dim) ||
      (spec_.qvel_dim > 0 && d.qvel_dim != spec_.qvel_dim)) {
    return Status::Error(d.source + ": dataset qpos/qvel dims (" + std::to_string(d.qpos_dim) +
                         "/" + std::to_string(d.qvel_dim) + ") do not match the table's (" +
                         std::to_string(spec_.qpos_dim) + "/" + std::to_string(spec_.qvel_dim) +
                         ")");
  }
  // Under the lock only for the bookkeeping; the copy needs the exclusive use LoadOffline asks.
#define DFC_LOAD_COLUMN(name, width)                                   \
  if (ColumnWidth(Index(ColumnId::name)) > 0) {                        \
    std::memcpy(columns_[Index(ColumnId::name)].data(), d.name.data(), \
                d.name.size() * sizeof(float));                        \
  }
  DFC_STORED_COLUMNS(DFC_LOAD_COLUMN)
#undef DFC_LOAD_COLUMN
  MutexLock lock(mu_);
  offline_rows_ = d.size();
  size_ = d.size();
  cursor_ = d.size() % spec_.capacity;
  total_appended_ = 0;
  return Status::Ok();
}

void ReplayTable::Append(const TransitionView& t) {
  MutexLock lock(mu_);
  const std::int64_t row = cursor_;
  // A width-one column takes the value, a wider one its row (PutRow: none for a null pointer,
  // such as the qpos of a producer without state, or an absent column).
#define DFC_PUT_COLUMN(name, width)                                                     \
  PutRow(t.name, columns_[Index(ColumnId::name)].data(), static_cast<std::size_t>(row), \
         static_cast<std::size_t>(ColumnWidth(Index(ColumnId::name))));
  DFC_STORED_COLUMNS(DFC_PUT_COLUMN)
#undef DFC_PUT_COLUMN
  cursor_ = (cursor_ + 1) % spec_.capacity;
  if (size_ < spec_.capacity) ++size_;
  ++total_appended_;
}

Batch ReplayTable::MakeBatch(int rows) const {
  return dfc::MakeBatch(rows, spec_.obs_dim, spec_.action_dim);
}

void ReplayTable::CopyRow(std::int64_t src, int out, Batch& b) const {
  // The batch holds the transition columns, which are the table's under the same ids.
#define DFC_COPY_ROW(name, width)                                                           \
  if constexpr (DFC_ROW_IS_VALUE(width)) {                                                  \
    b.name[out] = columns_[Index(ColumnId::name)][src];                                     \
  } else {                                                                                  \
    const std::size_t w = static_cast<std::size_t>(widths_[Index(ColumnId::name)]);         \
    std::memcpy(b.name.data() + static_cast<std::size_t>(out) * w,                          \
                columns_[Index(ColumnId::name)].data() + static_cast<std::size_t>(src) * w, \
                sizeof(float) * w);                                                         \
  }
  DFC_TRANSITION_COLUMNS(DFC_COPY_ROW)
#undef DFC_COPY_ROW
}

void ReplayTable::Sample(Rng& rng, Batch& batch) const {
  MutexLock lock(mu_);
  DFC_CHECK(size_ > 0) << "Sample from an empty replay table";
  // Draw indices in chunks, then copy with the rows a few ahead already requested from memory:
  // the table is far larger than the caches and each row is a handful of cache misses.
  constexpr int kChunk = 64, kAhead = 8;
  std::int64_t idx[kChunk];
  const int o = spec_.obs_dim;
  for (int begin = 0; begin < batch.rows; begin += kChunk) {
    const int n = std::min(kChunk, batch.rows - begin);
    for (int i = 0; i < n; ++i) idx[i] = UniformIndex(rng, size_);
    for (int i = 0; i < n; ++i) {
      if (i + kAhead < n) {
        const std::int64_t r = idx[i + kAhead];
        __builtin_prefetch(columns_[Index(ColumnId::observations)].data() + r * o);
        __builtin_prefetch(columns_[Index(ColumnId::next_observations)].data() + r * o);
        __builtin_prefetch(columns_[Index(ColumnId::actions)].data() + r * spec_.action_dim);
      }
      CopyRow(idx[i], begin + i, batch);
    }
  }
}

void ReplayTable::RestoreRows(std::int64_t size, std::int64_t offline_rows,
                              std::int64_t write_cursor, std::int64_t total_appended) {
  DFC_CHECK(size >= 0 && size <= spec_.capacity && write_cursor >= 0 &&
            write_cursor < spec_.capacity)
      << "inconsistent restore";
  MutexLock lock(mu_);
  size_ = size;
  offline_rows_ = offline_rows;
  cursor_ = write_cursor;
  total_appended_ = total_appended;
}

}  // namespace dfc::replay
