#include "common/dds/qos.h"

#include "common/check.h"
#include "common/transport/topic_traits.h"

namespace dfc::dds {
namespace {

using transport::TopicTraits;

enum class Durability { kVolatile, kTransientLocal };

// Streams: a writer that cannot hand over a batch in 50 ms reports it instead of stalling the
// actor's or replay's loop. Weights: a 3.2 MB sample with Cyclone's default watermarks needs
// ~100 ms to drain, so 1 s. Small latched state (status, control): 100 ms.
constexpr dds_duration_t kStreamBlocking = DDS_MSECS(50);
constexpr dds_duration_t kPolicyBlocking = DDS_SECS(1);
constexpr dds_duration_t kStateBlocking = DDS_MSECS(100);

template <typename T>
Qos Make(Durability durability, dds_duration_t max_blocking) {
  // The table in topic_traits.h and the durability named here must agree.
  const bool transient_local = durability == Durability::kTransientLocal;
  DFC_CHECK(transient_local == TopicTraits<T>::kTransientLocal) << TopicTraits<T>::kTopic;
  Qos qos(dds_create_qos());
  dds_qset_reliability(qos.get(), DDS_RELIABILITY_RELIABLE, max_blocking);
  dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, TopicTraits<T>::kDepth);
  if (transient_local) {
    dds_qset_durability(qos.get(), DDS_DURABILITY_TRANSIENT_LOCAL);
    // What a late reader gets: the newest sample of each key, however deep the live history.
    dds_qset_durability_service(qos.get(), /*service_cleanup_delay=*/0, DDS_HISTORY_KEEP_LAST,
                                /*history_depth=*/1, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED,
                                DDS_LENGTH_UNLIMITED);
  } else {
    dds_qset_durability(qos.get(), DDS_DURABILITY_VOLATILE);
  }
  return qos;
}

}  // namespace

Qos PolicyQos() {
  return Make<transport::PolicyWeights>(Durability::kTransientLocal, kPolicyBlocking);
}
Qos TransitionQos() {
  return Make<transport::TransitionBatch>(Durability::kVolatile, kStreamBlocking);
}
Qos SampleRequestQos() {
  return Make<transport::SampleRequest>(Durability::kVolatile, kStreamBlocking);
}
Qos SampleBatchQos() {
  return Make<transport::SampleBatch>(Durability::kVolatile, kStreamBlocking);
}
Qos StatusQos() {
  return Make<transport::ProcessStatus>(Durability::kTransientLocal, kStateBlocking);
}
Qos ControlQos() { return Make<transport::Control>(Durability::kTransientLocal, kStateBlocking); }
Qos EvalRequestQos() {
  return Make<transport::EvalRequest>(Durability::kTransientLocal, kStateBlocking);
}
Qos EvalResultQos() { return Make<transport::EvalResult>(Durability::kVolatile, kStreamBlocking); }

}  // namespace dfc::dds
