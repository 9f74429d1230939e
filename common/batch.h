// Batch: a sampled batch of transitions as training reads it — row-major float32 columns,
// `rows` rows, owned by the caller and reused for every step (made once, so a step allocates
// nothing). The replay table samples into one, the learner role copies transport batches into
// one, and the agents read it. It lives here, apart from replay/, so that the agents depend on
// nothing but dfc_common.
#pragma once

#include <cstddef>

#include "common/aligned_buffer.h"
#include "common/check.h"

namespace dfc {

struct Batch {
  int rows = 0;
  AlignedBuffer<float> observations, actions, rewards, next_observations, masks, terminals;
};

// A batch of `rows` rows for the given widths (zero-filled).
inline Batch MakeBatch(int rows, int obs_dim, int action_dim) {
  DFC_CHECK(rows > 0) << "batch needs rows";
  Batch b;
  b.rows = rows;
  const auto n = static_cast<std::size_t>(rows);
  b.observations = AlignedBuffer<float>(n * obs_dim);
  b.actions = AlignedBuffer<float>(n * action_dim);
  b.rewards = AlignedBuffer<float>(n);
  b.next_observations = AlignedBuffer<float>(n * obs_dim);
  b.masks = AlignedBuffer<float>(n);
  b.terminals = AlignedBuffer<float>(n);
  return b;
}

}  // namespace dfc
