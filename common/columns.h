// The transition columns, spelled once. Every type and function that lists the columns of a
// transition expands these lists, so a new column is one line here (plus its IDL member):
// Batch and MakeBatch (common/batch.h), the transport batches with Clear / Seal / Validate
// (common/transport/messages.{h,cc}), their IDL conversions (common/dds/convert.cc), the
// learner's copy of a sample batch (learner/trainer/credited_batch_source.cc) and the replay's
// (replay/server.cc).
//
// Each entry is X(name, width): a float32 column of `rows x width` values, row-major, where width
// is `obs` (obs_dim), `action` (action_dim) or `one`; ColumnDims gives the numbers. Order is
// significant: checksums run over the columns in this order.
//
//   DFC_SAMPLE_COLUMNS      what a sampled batch carries (the learner needs no terminals)
//   DFC_TRANSITION_COLUMNS  those and terminals: what actors send and the table stores
#pragma once

#include <cstddef>

#define DFC_SAMPLE_COLUMNS(X) \
  X(observations, obs)        \
  X(actions, action)          \
  X(rewards, one)             \
  X(next_observations, obs)   \
  X(masks, one)

#define DFC_TRANSITION_COLUMNS(X) \
  DFC_SAMPLE_COLUMNS(X)           \
  X(terminals, one)

namespace dfc {

// The widths the lists' `width` names: dims.obs, dims.action, dims.one.
struct ColumnDims {
  std::size_t obs = 0;
  std::size_t action = 0;
  std::size_t one = 1;
};

}  // namespace dfc
