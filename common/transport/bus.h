// Bus: the typed publish / subscribe channels dfc's processes talk over, one per message type
// (messages.h), each with the delivery semantics of its DDS topic (docs/architecture.md, "Topics
// and delivery semantics"; stated once, in TopicTraits<T>::kQos, topic_traits.h):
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
//   ReplayAck         dfc_replay_ack      the newest                   1 (key: replay_id)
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
#include "common/transport/topic_traits.h"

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

// One factory pair per topic of DFC_TOPICS (topic_traits.h): Name##Publisher(), Name##Subscriber(),
// the virtual functions an implementation overrides. Callers name the message type instead, as the
// roles do: bus.MakePublisher<SampleBatch>(), bus.MakeSubscriber<ProcessStatus>().
class Bus {
 public:
  virtual ~Bus() = default;
#define DFC_BUS_TOPIC(Type, Name, Idl)                                      \
  virtual StatusOr<std::unique_ptr<Publisher<Type>>> Name##Publisher() = 0; \
  virtual StatusOr<std::unique_ptr<Subscriber<Type>>> Name##Subscriber() = 0;
  DFC_TOPICS(DFC_BUS_TOPIC)
#undef DFC_BUS_TOPIC

  template <typename T>
  StatusOr<std::unique_ptr<Publisher<T>>> MakePublisher();
  template <typename T>
  StatusOr<std::unique_ptr<Subscriber<T>>> MakeSubscriber();
};

#define DFC_BUS_GENERIC(Type, Name, Idl)                                           \
  template <>                                                                      \
  inline StatusOr<std::unique_ptr<Publisher<Type>>> Bus::MakePublisher<Type>() {   \
    return Name##Publisher();                                                      \
  }                                                                                \
  template <>                                                                      \
  inline StatusOr<std::unique_ptr<Subscriber<Type>>> Bus::MakeSubscriber<Type>() { \
    return Name##Subscriber();                                                     \
  }
DFC_TOPICS(DFC_BUS_GENERIC)
#undef DFC_BUS_GENERIC

}  // namespace dfc::transport
