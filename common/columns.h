// The transition columns, spelled once. Every type and function that lists the columns of a
// transition expands these lists, so a new column is one line here (plus its IDL member):
// Batch and MakeBatch (common/batch.h), the rows (common/column_row.h), the transport batches
// with Clear / Append / Seal / Validate (common/transport/messages.{h,cc}), their IDL conversions
// (common/dds/convert.cc), the learner's copy of a sample batch
// (learner/trainer/credited_batch_source.cc), and on the replay side the Dataset and its Validate
// (replay/dataset.{h,cc}), the table's columns, rows and append (replay/table.{h,cc}), the
// snapshots (replay/snapshot.cc) and the server (replay/replay_process.cc).
//
// Each entry is X(name, width): a float32 column of `rows x width` values, row-major, where width
// is `obs` (obs_dim), `action` (action_dim), `one`, or for the stored state `qpos` / `qvel`;
// ColumnDims gives the numbers. Order is significant: checksums run over the columns in this
// order, and the snapshot files list them in it.
//
//   DFC_SAMPLE_COLUMNS      what a sampled batch carries (the learner needs no terminals)
//   DFC_TRANSITION_COLUMNS  those and terminals: what actors send and the table samples from
//   DFC_STORED_COLUMNS      those and the simulator state before the action (qpos, qvel; width 0
//                           when a dataset has none): what a Dataset and the replay table hold
//
// DFC_TEST_EXTRA_COLUMN (the CMake option of the same name, OFF by default) adds a column
// `test_extra` of width one to the sample list, and to idl/dfc.idl through idlc's -D: the proof
// that a new column is this one line plus its IDL member (docs/architecture.md, "One column list").
#pragma once

#include <cstddef>

#include "common/column_options.h"  // generated: defines DFC_TEST_EXTRA_COLUMN when it is ON

#ifdef DFC_TEST_EXTRA_COLUMN
#define DFC_TEST_EXTRA_COLUMN_ENTRY(X) X(test_extra, one)
#else
#define DFC_TEST_EXTRA_COLUMN_ENTRY(X)
#endif

#define DFC_SAMPLE_COLUMNS(X) \
  X(observations, obs)        \
  X(actions, action)          \
  X(rewards, one)             \
  X(next_observations, obs)   \
  X(masks, one)               \
  DFC_TEST_EXTRA_COLUMN_ENTRY(X)

#define DFC_TRANSITION_COLUMNS(X) \
  DFC_SAMPLE_COLUMNS(X)           \
  X(terminals, one)

#define DFC_STORED_COLUMNS(X) \
  DFC_TRANSITION_COLUMNS(X)   \
  X(qpos, qpos)               \
  X(qvel, qvel)

namespace dfc {

// The widths the lists' `width` names: dims.obs, dims.action, dims.one, dims.qpos, dims.qvel.
struct ColumnDims {
  std::size_t obs = 0;
  std::size_t action = 0;
  std::size_t one = 1;
  std::size_t qpos = 0;
  std::size_t qvel = 0;
};

// A stored column's index: its place in DFC_STORED_COLUMNS (ColumnId::rewards is 2), so an index
// and the list cannot disagree.
enum class ColumnId : int {
#define DFC_COLUMN_ID(name, width) name,
  DFC_STORED_COLUMNS(DFC_COLUMN_ID)
#undef DFC_COLUMN_ID
};

#define DFC_COLUMN_COUNT(name, width) +1
inline constexpr int kNumStoredColumns = 0 DFC_STORED_COLUMNS(DFC_COLUMN_COUNT);
inline constexpr int kNumTransitionColumns = 0 DFC_TRANSITION_COLUMNS(DFC_COLUMN_COUNT);
inline constexpr int kNumSampleColumns = 0 DFC_SAMPLE_COLUMNS(DFC_COLUMN_COUNT);
#undef DFC_COLUMN_COUNT

constexpr int Index(ColumnId c) { return static_cast<int>(c); }

// The stored columns' names, by index: the names of their members, snapshot columns and IDL
// members.
inline constexpr const char* kColumnNames[kNumStoredColumns] = {
#define DFC_COLUMN_NAME(name, width) #name,
    DFC_STORED_COLUMNS(DFC_COLUMN_NAME)
#undef DFC_COLUMN_NAME
};

}  // namespace dfc
