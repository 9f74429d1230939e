// The QoS of each dfc topic, one function per topic, used for the topic and for its writers and
// readers alike (so both ends always agree). The table is bus.h's (and docs/architecture.md
// section 2); the history depths come from common/transport/topic_traits.h, which InProcessBus
// reads too.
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
//
// Never KEEP_ALL: a KEEP_ALL writer waits for its slowest reader, so one dead actor or replay
// would stall every writer and starve the healthy readers for a whole lease (measured:
// docs/architecture.md section 2).
// Keep-last writers only block while their unacknowledged bytes exceed Internal/Watermarks/WhcHigh,
// and then at most for the max blocking time, after which Write reports a timeout.
// Transient-local topics keep the newest sample per key in the writer (durability service
// history keep-last 1) for readers that join later; it goes when the writer goes.
#pragma once

#include "common/dds/entity.h"

namespace dfc::dds {

Qos PolicyQos();
Qos TransitionQos();
Qos SampleRequestQos();
Qos SampleBatchQos();
Qos StatusQos();
Qos ControlQos();
Qos EvalRequestQos();
Qos EvalResultQos();

}  // namespace dfc::dds
