// ReplayTable: the transitions training samples from — the offline dataset first, then online
// transitions appended as a FIFO ring over the whole capacity (FQL's buffer: the dataset becomes
// the buffer, the write pointer starts after it, and offline rows are overwritten, oldest first,
// only once online data has filled the rest).
//
// Columns (float32, row-major, preallocated for `capacity` rows at construction, so appends and
// sampling never allocate or page-fault): DFC_STORED_COLUMNS (common/columns.h), that is the
// transition columns and qpos / qvel when the spec has them.
//
// Sampling is uniform with replacement over the rows present, seeded by the caller's Rng, into a
// caller-owned Batch made once by MakeBatch.
//
// Thread-safety: Append from one thread while Sample runs on another is supported
// (one mutex, held for the copy of a batch or a row); LoadOffline and RestoreRows need exclusive
// use (no concurrent calls). The bookkeeping (size, write cursor, append count, offline rows) is
// guarded by the mutex. The column memory is not: Append and Sample touch it under the mutex, but
// UnsafeColumnData hands it out raw, for snapshots and tests that hold the table exclusively.
#pragma once

#include <cstdint>

#include "common/aligned_buffer.h"
#include "common/batch.h"
#include "common/column_row.h"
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

// One transition, as an actor produces it: a row of DFC_STORED_COLUMNS (common/column_row.h),
// pointers to obs_dim / action_dim / q*_dim floats and the values of the width-one columns. qpos
// and qvel may be null (the row then leaves the table's state columns as they were).
struct TransitionView {
  DFC_STORED_COLUMNS(DFC_ROW_MEMBER)
};

class ReplayTable {
 public:
  explicit ReplayTable(TableSpec spec);

  const TableSpec& spec() const { return spec_; }
  std::int64_t capacity() const { return spec_.capacity; }
  std::int64_t size() const;
  std::int64_t offline_rows() const;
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

  // Raw column access for snapshots and tests: column c (ColumnId's index), capacity x width
  // floats, in DFC_STORED_COLUMNS' order (common/columns.h; ColumnName spells it). Unsafe: not
  // under the mutex, so the caller must hold the table exclusively (no Append or Sample running).
  static constexpr int kNumColumns = kNumStoredColumns;
  static const char* ColumnName(int column) { return kColumnNames[column]; }
  int ColumnWidth(int column) const { return widths_[column]; }
  float* UnsafeColumnData(int column) { return columns_[column].data(); }
  const float* UnsafeColumnData(int column) const { return columns_[column].data(); }
  // After a snapshot's rows were written into the columns: sets the bookkeeping.
  void RestoreRows(std::int64_t size, std::int64_t offline_rows, std::int64_t write_cursor,
                   std::int64_t total_appended);

 private:
  void CopyRow(std::int64_t src, int out_row, Batch& batch) const DFC_REQUIRES(mu_);

  TableSpec spec_;
  int widths_[kNumColumns] = {};
  AlignedBuffer<float> columns_[kNumColumns];
  mutable Mutex mu_;
  std::int64_t offline_rows_ DFC_GUARDED_BY(mu_) = 0;
  std::int64_t size_ DFC_GUARDED_BY(mu_) = 0;
  std::int64_t cursor_ DFC_GUARDED_BY(mu_) = 0;
  std::int64_t total_appended_ DFC_GUARDED_BY(mu_) = 0;
};

}  // namespace dfc::replay
