// TableBatchSource: uniform samples (with replacement) from an in-process replay table, seeded
// by the run's sampler Rng, which checkpoints save so that a resumed run draws the same batches.
// Never ends. Thread-safety: none (the table's own locking covers concurrent appends).
#pragma once

#include "common/rng.h"
#include "learner/trainer/batch_source.h"
#include "replay/table.h"

namespace dfc::learner {

class TableBatchSource final : public BatchSource {
 public:
  TableBatchSource(const replay::ReplayTable& table, Rng& sampler)
      : table_(table), sampler_(sampler) {}

  StatusOr<bool> Next(Batch& batch) override {
    table_.Sample(sampler_, batch);
    return true;
  }

 private:
  const replay::ReplayTable& table_;
  Rng& sampler_;
};

}  // namespace dfc::learner
