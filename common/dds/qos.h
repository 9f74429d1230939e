// The DDS QoS of each dfc topic, made from its transport::TopicTraits<T>::kQos
// (common/transport/topic_traits.h, the one place a topic's semantics are stated) and used for the
// topic and for its writers and readers alike, so both ends always agree. The table is bus.h's
// (and docs/architecture.md, "Topics and delivery semantics"):
//
//   topic               reliability (max blocking)  durability        history
//   dfc_policy          reliable (1 s)              transient-local   keep-last 1
//   dfc_transitions     reliable (50 ms)            volatile          keep-last 256 per actor
//   dfc_sample_request  reliable (50 ms)            volatile          keep-last 16 per learner
//   dfc_sample_batch    reliable (50 ms)            volatile          keep-last 8 per learner
//   dfc_status          reliable (100 ms)           transient-local   keep-last 1 per role + id
//   dfc_control         reliable (100 ms)           transient-local   keep-last 1 per channel
//   dfc_eval_request    reliable (100 ms)           transient-local   keep-last 1 per channel
//   dfc_eval_result     reliable (50 ms)            volatile          keep-last 16 per actor
//   dfc_replay_ack      reliable (100 ms)           transient-local   keep-last 1 per replay
//
// Never KEEP_ALL: a KEEP_ALL writer waits for its slowest reader, so one dead actor or replay
// would stall every writer and starve the healthy readers for a whole lease (measured:
// docs/architecture.md, "Topics and delivery semantics").
// Keep-last writers only block while their unacknowledged bytes exceed Internal/Watermarks/WhcHigh,
// and then at most for the max blocking time, after which Write reports a timeout.
// Transient-local topics keep the newest sample per key in the writer (durability service
// history keep-last 1) for readers that join later; it goes when the writer goes.
#pragma once

#include "common/dds/entity.h"
#include "common/transport/topic_traits.h"

namespace dfc::dds {

// The Cyclone QoS for semantics `qos`: reliable with its max blocking time, keep-last `depth`,
// its durability (transient-local with a durability service of keep-last 1).
Qos MakeQos(const transport::TopicQos& qos);

// T's topic QoS (T one of DFC_TOPICS).
template <typename T>
Qos TopicQos() {
  return MakeQos(transport::TopicTraits<T>::kQos);
}

}  // namespace dfc::dds
