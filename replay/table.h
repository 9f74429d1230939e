// ReplayTable: the transitions training samples from — the offline dataset first, then online
// transitions appended as a FIFO ring over the whole capacity (FQL's buffer: the dataset becomes
// the buffer, the write pointer starts after it, and offline rows are overwritten, oldest first,
// only once online data has filled the rest).
//
// Columns (float32, row-major, preallocated for `capacity` rows at construction, so appends and
// sampling never allocate or page-fault): observations, actions, rewards, next_observations, masks,
// terminals, and qpos / qvel when the spec has them.
//
// Sampling is uniform with replacement over the rows present, seeded by the caller's Rng, into a
// caller-owned Batch made once by MakeBatch.
//
// Thread-safety: Append from one thread while Sample runs on another is supported
// (one mutex, held for the copy of a batch or a row); LoadOffline and RestoreRows need exclusive
// use (no concurrent calls).
#pragma once

#include <cstdint>

#include "common/aligned_buffer.h"
#include "common/batch.h"
#include "common/columns.h"
#include "common/mutex.h"
#include "common/rng.h"
#include "common/status.h"
#include "replay/dataset.h"

namespace dfc::replay {

struct TableSpec {
  int obs_dim = 0;
  int action_dim = 0;
  int qpos_dim = 0;
  int qvel_dim = 0;
  std::int64_t capacity = 0;
};

// One transition, as an actor produces it; pointers to obs_dim / action_dim / q*_dim floats.
struct TransitionView {
  const float* observation = nullptr;
  const float* action = nullptr;
  float reward = 0;
  const float* next_observation = nullptr;
  float mask = 1;
  float terminal = 0;
  const float* qpos = nullptr;  // may be null when the spec has no qpos
  const float* qvel = nullptr;
};

class ReplayTable {
 public:
  explicit ReplayTable(TableSpec spec);

  const TableSpec& spec() const { return spec_; }
  std::int64_t capacity() const { return spec_.capacity; }
  std::int64_t size() const;
  std::int64_t offline_rows() const { return offline_rows_; }
  std::int64_t total_appended() const;  // online transitions ever appended
  std::int64_t write_cursor() const;    // the ring slot the next append overwrites

  // Copies the dataset into rows [0, n) and puts the write pointer after it. The dataset's dims
  // must match the spec and n <= capacity.
  Status LoadOffline(const Dataset& dataset);

  // Appends online transitions (FIFO ring).
  void Append(const TransitionView& t);

  Batch MakeBatch(int rows) const;
  // Fills batch.rows uniform samples (with replacement). Requires size() > 0.
  void Sample(Rng& rng, Batch& batch) const;

  // Raw column access for snapshots: column c, capacity x width floats. The order is
  // DFC_TRANSITION_COLUMNS' (common/columns.h; ColumnName spells it, table_test checks it), then
  // qpos and qvel.
  enum Column {
    kObservations,
    kActions,
    kRewards,
    kNextObservations,
    kMasks,
    kTerminals,
    kQpos,
    kQvel,
    kNumColumns
  };
  static const char* ColumnName(int column);
  int ColumnWidth(int column) const;
  float* column_data(int column) { return columns_[column].data(); }
  const float* column_data(int column) const { return columns_[column].data(); }
  // After a snapshot's rows were written into the columns: sets the bookkeeping.
  void RestoreRows(std::int64_t size, std::int64_t offline_rows, std::int64_t write_cursor,
                   std::int64_t total_appended);

 private:
  void CopyRow(std::int64_t src, int out_row, Batch& batch) const DFC_REQUIRES(mu_);

  TableSpec spec_;
  int widths_[kNumColumns] = {};
  AlignedBuffer<float> columns_[kNumColumns];
  std::int64_t offline_rows_ = 0;
  mutable Mutex mu_;
  std::int64_t size_ DFC_GUARDED_BY(mu_) = 0;
  std::int64_t cursor_ DFC_GUARDED_BY(mu_) = 0;
  std::int64_t total_appended_ DFC_GUARDED_BY(mu_) = 0;
};

}  // namespace dfc::replay
