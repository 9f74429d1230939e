#include "replay/table.h"

#include <algorithm>
#include <cstring>
#include <string>
#include <string_view>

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
                        .action = static_cast<std::size_t>(spec_.action_dim)};
  int c = 0;
#define DFC_COLUMN_WIDTH(name, width) widths_[c++] = static_cast<int>(dims.width);
  DFC_TRANSITION_COLUMNS(DFC_COLUMN_WIDTH)
#undef DFC_COLUMN_WIDTH
  widths_[kQpos] = spec_.qpos_dim;
  widths_[kQvel] = spec_.qvel_dim;
  for (int c = 0; c < kNumColumns; ++c) {
    columns_[c] = AlignedBuffer<float>(static_cast<std::size_t>(spec_.capacity) * ColumnWidth(c));
  }
}

const char* ReplayTable::ColumnName(int column) {
#define DFC_COLUMN_NAME(name, width) #name,
  static const char* kNames[kNumColumns] = {DFC_TRANSITION_COLUMNS(DFC_COLUMN_NAME) "qpos", "qvel"};
#undef DFC_COLUMN_NAME
  return kNames[column];
}

int ReplayTable::ColumnWidth(int column) const { return widths_[column]; }

std::int64_t ReplayTable::size() const {
  MutexLock lock(mu_);
  return size_;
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
#define DFC_COLUMN_SOURCE(name, width) &d.name,
  const std::vector<float>* sources[kNumColumns] = {
      DFC_TRANSITION_COLUMNS(DFC_COLUMN_SOURCE) & d.qpos, &d.qvel};
#undef DFC_COLUMN_SOURCE
  for (int c = 0; c < kNumColumns; ++c) {
    if (ColumnWidth(c) == 0) continue;
    std::memcpy(columns_[c].data(), sources[c]->data(), sources[c]->size() * sizeof(float));
  }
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
  auto put = [&](int c, const float* src) {
    const int w = ColumnWidth(c);
    if (w > 0 && src != nullptr) {
      std::memcpy(columns_[c].data() + row * w, src, sizeof(float) * w);
    }
  };
  put(kObservations, t.observation);
  put(kActions, t.action);
  put(kNextObservations, t.next_observation);
  put(kQpos, t.qpos);
  put(kQvel, t.qvel);
  columns_[kRewards][row] = t.reward;
  columns_[kMasks][row] = t.mask;
  columns_[kTerminals][row] = t.terminal;
  cursor_ = (cursor_ + 1) % spec_.capacity;
  if (size_ < spec_.capacity) ++size_;
  ++total_appended_;
}

Batch ReplayTable::MakeBatch(int rows) const {
  return dfc::MakeBatch(rows, spec_.obs_dim, spec_.action_dim);
}

void ReplayTable::CopyRow(std::int64_t src, int out, Batch& b) const {
  // Column c of the table is the c-th of the list (ColumnName), so the batch's columns follow it.
  int c = 0;
#define DFC_COPY_ROW(name, width)                                                           \
  if constexpr (std::string_view(#width) == "one") {                                        \
    b.name[out] = columns_[c][src];                                                         \
  } else {                                                                                  \
    const std::size_t w = static_cast<std::size_t>(widths_[c]);                             \
    std::memcpy(b.name.data() + static_cast<std::size_t>(out) * w,                          \
                columns_[c].data() + static_cast<std::size_t>(src) * w, sizeof(float) * w); \
  }                                                                                         \
  ++c;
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
        __builtin_prefetch(columns_[kObservations].data() + r * o);
        __builtin_prefetch(columns_[kNextObservations].data() + r * o);
        __builtin_prefetch(columns_[kActions].data() + r * spec_.action_dim);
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
