// BatchSource: where the Trainer's batches come from — the seam between the training loop and
// the data path. Two implementations: TableBatchSource (an in-process replay table: `dfc train`)
// and CreditedBatchSource (the replay server's batches over a transport::Bus, through the credit
// protocol: the learner role). Tests drive the Trainer with a fake one.
//
// Thread-safety: none; the Trainer's thread calls Next.
#pragma once

#include "common/batch.h"
#include "common/status.h"

namespace dfc::learner {

class BatchSource {
 public:
  virtual ~BatchSource() = default;
  // Fills `batch` (made for the agent's batch size and the run's dims) with the next training
  // batch. Returns false when the source ends before one arrives (a stop while waiting); an
  // error ends the run.
  virtual StatusOr<bool> Next(Batch& batch) = 0;
};

}  // namespace dfc::learner
