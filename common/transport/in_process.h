// InProcessBus: the Bus of bus.h inside one process (the tests of the roles), with the same
// delivery semantics as the DDS topics: per-key history depth (the oldest sample of a key is
// replaced when a subscriber falls behind), the newest sample per key kept for late subscribers on
// transient-local topics, and a subscriber that never takes costing the publisher nothing.
//
// Publishers and subscribers made from one InProcessBus see each other; two buses never do.
// Thread-safety: the bus and everything it makes are safe to use from any threads (each channel
// has its own mutex); one Publisher / Subscriber object at a time per thread as in bus.h.
#pragma once

#include <memory>

#include "common/transport/bus.h"

namespace dfc::transport {

class InProcessBus final : public Bus {
 public:
  InProcessBus();
  ~InProcessBus() override;

#define DFC_IN_PROCESS_TOPIC(Type, Name, Idl)                            \
  StatusOr<std::unique_ptr<Publisher<Type>>> Name##Publisher() override; \
  StatusOr<std::unique_ptr<Subscriber<Type>>> Name##Subscriber() override;
  DFC_TOPICS(DFC_IN_PROCESS_TOPIC)
#undef DFC_IN_PROCESS_TOPIC

 private:
  struct Channels;
  std::shared_ptr<Channels> channels_;
};

}  // namespace dfc::transport
