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

  StatusOr<std::unique_ptr<Publisher<PolicyWeights>>> PolicyPublisher() override;
  StatusOr<std::unique_ptr<Subscriber<PolicyWeights>>> PolicySubscriber() override;
  StatusOr<std::unique_ptr<Publisher<TransitionBatch>>> TransitionPublisher() override;
  StatusOr<std::unique_ptr<Subscriber<TransitionBatch>>> TransitionSubscriber() override;
  StatusOr<std::unique_ptr<Publisher<SampleRequest>>> SampleRequestPublisher() override;
  StatusOr<std::unique_ptr<Subscriber<SampleRequest>>> SampleRequestSubscriber() override;
  StatusOr<std::unique_ptr<Publisher<SampleBatch>>> SampleBatchPublisher() override;
  StatusOr<std::unique_ptr<Subscriber<SampleBatch>>> SampleBatchSubscriber() override;
  StatusOr<std::unique_ptr<Publisher<ProcessStatus>>> StatusPublisher() override;
  StatusOr<std::unique_ptr<Subscriber<ProcessStatus>>> StatusSubscriber() override;
  StatusOr<std::unique_ptr<Publisher<Control>>> ControlPublisher() override;
  StatusOr<std::unique_ptr<Subscriber<Control>>> ControlSubscriber() override;
  StatusOr<std::unique_ptr<Publisher<EvalRequest>>> EvalRequestPublisher() override;
  StatusOr<std::unique_ptr<Subscriber<EvalRequest>>> EvalRequestSubscriber() override;
  StatusOr<std::unique_ptr<Publisher<EvalResult>>> EvalResultPublisher() override;
  StatusOr<std::unique_ptr<Subscriber<EvalResult>>> EvalResultSubscriber() override;

 private:
  struct Channels;
  std::shared_ptr<Channels> channels_;
};

}  // namespace dfc::transport
