// Tests that the DDS QoS every topic gets from its TopicTraits (common/dds/qos.h over
// common/transport/topic_traits.h) is the QoS dfc has always put on the wire: reliability and max
// blocking time, durability (and the durability service of transient-local topics), history kind
// and depth, and the topic's name. Cyclone's tools, older binaries on the same domain and the
// multi-process tests depend on these; the table below is what they were before the QoS moved
// into the traits (docs/architecture.md, "Topics and delivery semantics"). A topic added to
// DFC_TOPICS without a row here fails the first test.
#include <dds/dds.h>
#include <gtest/gtest.h>

#include <map>
#include <string>

#include "common/dds/qos.h"
#include "common/transport/topic_traits.h"

namespace dfc::dds {
namespace {

struct WireQos {
  bool transient_local;
  int depth;
  dds_duration_t max_blocking;
};

const std::map<std::string, WireQos>& Expected() {
  static const auto* table = new std::map<std::string, WireQos>{
      {"dfc_policy", {true, 1, DDS_SECS(1)}},
      {"dfc_transitions", {false, 256, DDS_MSECS(50)}},
      {"dfc_sample_request", {false, 16, DDS_MSECS(50)}},
      {"dfc_sample_batch", {false, 8, DDS_MSECS(50)}},
      {"dfc_status", {true, 1, DDS_MSECS(100)}},
      {"dfc_control", {true, 1, DDS_MSECS(100)}},
      {"dfc_eval_request", {true, 1, DDS_MSECS(100)}},
      {"dfc_eval_result", {false, 16, DDS_MSECS(50)}},
      {"dfc_replay_ack", {true, 1, DDS_MSECS(100)}},
  };
  return *table;
}

template <typename T>
void ExpectWireQos(std::map<std::string, int>& seen) {
  const std::string topic = transport::TopicTraits<T>::kTopic;
  ++seen[topic];
  const auto row = Expected().find(topic);
  ASSERT_NE(row, Expected().end()) << topic << " has no row in the table";
  const WireQos& want = row->second;
  const Qos qos = TopicQos<T>();

  dds_reliability_kind_t reliability;
  dds_duration_t max_blocking = 0;
  ASSERT_TRUE(dds_qget_reliability(qos.get(), &reliability, &max_blocking)) << topic;
  EXPECT_EQ(reliability, DDS_RELIABILITY_RELIABLE) << topic;
  EXPECT_EQ(max_blocking, want.max_blocking) << topic;

  dds_history_kind_t history;
  int32_t depth = 0;
  ASSERT_TRUE(dds_qget_history(qos.get(), &history, &depth)) << topic;
  EXPECT_EQ(history, DDS_HISTORY_KEEP_LAST) << topic;
  EXPECT_EQ(depth, want.depth) << topic;

  dds_durability_kind_t durability;
  ASSERT_TRUE(dds_qget_durability(qos.get(), &durability)) << topic;
  EXPECT_EQ(durability,
            want.transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE)
      << topic;

  dds_duration_t cleanup = -1;
  dds_history_kind_t service_history;
  int32_t service_depth = 0, max_samples = 0, max_instances = 0, max_per_instance = 0;
  const bool has_service =
      dds_qget_durability_service(qos.get(), &cleanup, &service_history, &service_depth,
                                  &max_samples, &max_instances, &max_per_instance);
  EXPECT_EQ(has_service, want.transient_local) << topic;
  if (has_service) {
    // A late reader gets the newest sample of each key, however deep the live history.
    EXPECT_EQ(cleanup, 0) << topic;
    EXPECT_EQ(service_history, DDS_HISTORY_KEEP_LAST) << topic;
    EXPECT_EQ(service_depth, 1) << topic;
    EXPECT_EQ(max_samples, DDS_LENGTH_UNLIMITED) << topic;
    EXPECT_EQ(max_instances, DDS_LENGTH_UNLIMITED) << topic;
    EXPECT_EQ(max_per_instance, DDS_LENGTH_UNLIMITED) << topic;
  }
}

TEST(TopicQosTest, EveryTopicsQosFromItsTraitsIsWhatItWasOnTheWire) {
  std::map<std::string, int> seen;
#define DFC_EXPECT_WIRE_QOS(Type, Name, Idl) ExpectWireQos<transport::Type>(seen);
  DFC_TOPICS(DFC_EXPECT_WIRE_QOS)
#undef DFC_EXPECT_WIRE_QOS
  // Every row of the table is a topic of the list, each exactly once.
  EXPECT_EQ(seen.size(), Expected().size());
  for (const auto& [topic, count] : seen) EXPECT_EQ(count, 1) << topic;
}

// The in-process bus reads the same traits: its depths and durability are the table's too.
TEST(TopicQosTest, TheTraitsShortcutsAgreeWithTheTable) {
#define DFC_EXPECT_SHORTCUTS(Type, Name, Idl)                                   \
  {                                                                             \
    using Traits = transport::TopicTraits<transport::Type>;                     \
    const WireQos& want = Expected().at(Traits::kTopic);                        \
    EXPECT_EQ(Traits::kDepth, want.depth) << Traits::kTopic;                    \
    EXPECT_EQ(Traits::kTransientLocal, want.transient_local) << Traits::kTopic; \
  }
  DFC_TOPICS(DFC_EXPECT_SHORTCUTS)
#undef DFC_EXPECT_SHORTCUTS
}

}  // namespace
}  // namespace dfc::dds
