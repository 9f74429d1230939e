// Bus: the typed publish / subscribe channels dfc's processes talk over, one per message type
// (messages.h), each with the delivery semantics of its DDS topic (docs/architecture.md
// section 2):
//
//   type              topic               kept for a late subscriber   history per key
//   PolicyWeights     dfc_policy          the newest (transient-local) 1
//   TransitionBatch   dfc_transitions     nothing (volatile)           256 (key: actor_id)
//   SampleRequest     dfc_sample_request  nothing                      16 (key: learner_id)
//   SampleBatch       dfc_sample_batch    nothing                      8 (key: learner_id)
//   ProcessStatus     dfc_status          the newest per key           1 (key: role, id)
//   Control           dfc_control         the newest                   1 (key: channel)
//   EvalRequest       dfc_eval_request    the newest                   1 (key: channel)
//   EvalResult        dfc_eval_result     nothing                      16 (key: actor_id)
//
// "History per key" is what a subscriber that does not keep up may lose: the oldest samples of a
// key are replaced by newer ones (never KEEP_ALL: one dead reader would stall every writer).
// A Publisher never blocks longer than its topic's max blocking time; a slow or dead subscriber
// costs it nothing.
//
// Implementations: dds::DdsBus (common/dds, Cyclone DDS; across processes and hosts) and
// InProcessBus (in_process.h; one process, for tests: `dfc train` samples its table directly).
// Thread-safety: a Bus, and each Publisher / Subscriber it makes, may be used from one thread at
// a time; distinct publishers and subscribers may be used concurrently.
#pragma once

#include <chrono>
#include <memory>
#include <vector>

#include "common/status.h"
#include "common/transport/messages.h"

namespace dfc::transport {

template <typename T>
class Publisher {
 public:
  virtual ~Publisher() = default;
  // Sends one message. An error means it could not be sent (e.g. the network refused it within
  // the topic's blocking time); the caller decides whether to retry or count it.
  virtual Status Write(const T& message) = 0;
  // Subscribers currently matched (for "wait until someone listens" and for monitoring).
  virtual int matched() const = 0;
};

template <typename T>
class Subscriber {
 public:
  virtual ~Subscriber() = default;
  // Moves up to `max` received messages into `out` (appended, oldest first); returns how many.
  virtual int Take(std::vector<T>& out, int max) = 0;
  // Waits until a message is ready to take or `timeout` passes; true if one is ready.
  virtual bool Wait(std::chrono::milliseconds timeout) = 0;
  // Publishers currently matched.
  virtual int matched() const = 0;
};

class Bus {
 public:
  virtual ~Bus() = default;

  virtual StatusOr<std::unique_ptr<Publisher<PolicyWeights>>> PolicyPublisher() = 0;
  virtual StatusOr<std::unique_ptr<Subscriber<PolicyWeights>>> PolicySubscriber() = 0;
  virtual StatusOr<std::unique_ptr<Publisher<TransitionBatch>>> TransitionPublisher() = 0;
  virtual StatusOr<std::unique_ptr<Subscriber<TransitionBatch>>> TransitionSubscriber() = 0;
  virtual StatusOr<std::unique_ptr<Publisher<SampleRequest>>> SampleRequestPublisher() = 0;
  virtual StatusOr<std::unique_ptr<Subscriber<SampleRequest>>> SampleRequestSubscriber() = 0;
  virtual StatusOr<std::unique_ptr<Publisher<SampleBatch>>> SampleBatchPublisher() = 0;
  virtual StatusOr<std::unique_ptr<Subscriber<SampleBatch>>> SampleBatchSubscriber() = 0;
  virtual StatusOr<std::unique_ptr<Publisher<ProcessStatus>>> StatusPublisher() = 0;
  virtual StatusOr<std::unique_ptr<Subscriber<ProcessStatus>>> StatusSubscriber() = 0;
  virtual StatusOr<std::unique_ptr<Publisher<Control>>> ControlPublisher() = 0;
  virtual StatusOr<std::unique_ptr<Subscriber<Control>>> ControlSubscriber() = 0;
  virtual StatusOr<std::unique_ptr<Publisher<EvalRequest>>> EvalRequestPublisher() = 0;
  virtual StatusOr<std::unique_ptr<Subscriber<EvalRequest>>> EvalRequestSubscriber() = 0;
  virtual StatusOr<std::unique_ptr<Publisher<EvalResult>>> EvalResultPublisher() = 0;
  virtual StatusOr<std::unique_ptr<Subscriber<EvalResult>>> EvalResultSubscriber() = 0;
};

}  // namespace dfc::transport
