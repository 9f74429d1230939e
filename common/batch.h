// Batch: a sampled batch of transitions as training reads it — row-major float32 columns,
// `rows` rows, owned by the caller and reused for every step (made once, so a step allocates
// nothing). The replay table samples into one, the learner role copies transport batches into
// one, and the agents read it. It lives here, apart from replay/, so that the agents depend on
// nothing but dfc_common.
#pragma once

#include <cstddef>

#include "common/aligned_buffer.h"
#include "common/check.h"
#include "common/columns.h"

namespace dfc {

struct Batch {
  int rows = 0;
#define DFC_BATCH_COLUMN(name, width) AlignedBuffer<float> name;
  DFC_TRANSITION_COLUMNS(DFC_BATCH_COLUMN)
#undef DFC_BATCH_COLUMN
};

// A batch of `rows` rows for the given widths (zero-filled).
inline Batch MakeBatch(int rows, int obs_dim, int action_dim) {
  DFC_CHECK(rows > 0) << "batch needs rows";
  Batch b;
  b.rows = rows;
  const auto n = static_cast<std::size_t>(rows);
  const ColumnDims dims{.obs = static_cast<std::size_t>(obs_dim),
                        .action = static_cast<std::size_t>(action_dim)};
#define DFC_MAKE_COLUMN(name, width) b.name = AlignedBuffer<float>(n * dims.width);
  DFC_TRANSITION_COLUMNS(DFC_MAKE_COLUMN)
#undef DFC_MAKE_COLUMN
  return b;
}

}  // namespace dfc
