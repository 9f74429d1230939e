// The topics, once. DFC_TOPICS lists every message type with the name of its Bus factories
// (Name##Publisher / Name##Subscriber) and its idlc-generated struct: Bus, InProcessBus, DdsBus
// and the DDS type table (common/dds/idl_traits.h) expand it, so a new topic is one line there,
// its TopicTraits below, its ToIdl / FromIdl (common/dds/convert.h), its message and its IDL.
//
// TopicTraits<T>: each message type's topic name, key and delivery semantics (bus.h's table):
// the one place they are stated, read by both Bus implementations. InProcessBus honours kDepth and
// kTransientLocal; the DDS QoS (common/dds/qos.h) is made from all of kQos, at both ends of a
// topic.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

#include "common/transport/messages.h"

#define DFC_TOPICS(X)                                     \
  X(PolicyWeights, Policy, dfc_msg_PolicyWeights)         \
  X(TransitionBatch, Transition, dfc_msg_TransitionBatch) \
  X(SampleRequest, SampleRequest, dfc_msg_SampleRequest)  \
  X(SampleBatch, SampleBatch, dfc_msg_SampleBatch)        \
  X(ProcessStatus, Status, dfc_msg_Status)                \
  X(Control, Control, dfc_msg_Control)                    \
  X(EvalRequest, EvalRequest, dfc_msg_EvalRequest)        \
  X(EvalResult, EvalResult, dfc_msg_EvalResult)           \
  X(ReplayAck, ReplayAck, dfc_msg_ReplayAck)

namespace dfc::transport {

// What a subscriber that joins late gets: nothing (volatile), or the newest sample of each key
// for as long as a publisher of it lives (transient-local).
enum class Durability { kVolatile, kTransientLocal };

// A topic's delivery semantics. Every topic is reliable and keep-last (never KEEP_ALL: one dead
// reader would stall every writer).
struct TopicQos {
  Durability durability = Durability::kVolatile;
  int depth = 1;  // history kept per key: what a subscriber that falls behind may lose
  // The longest a Write may wait for room (the DDS writer's reliability max blocking time);
  // then it reports a timeout instead of stalling the writer's loop.
  std::chrono::milliseconds max_blocking{50};
};

// Streams: a writer that cannot hand over a batch in 50 ms reports it instead of stalling the
// actor's or replay's loop. Weights: a 3.2 MB sample with Cyclone's default watermarks needs
// ~100 ms to drain, so 1 s. Small latched state (status, control): 100 ms.
inline constexpr std::chrono::milliseconds kStreamBlocking{50};
inline constexpr std::chrono::milliseconds kPolicyBlocking{1000};
inline constexpr std::chrono::milliseconds kStateBlocking{100};

template <typename T>
struct TopicTraits;

// The fields every TopicTraits has: kTopic (the DDS topic name), kQos, and Key (the message's
// key, as InProcessBus keeps history per key; the IDL's @key members say the same to DDS).
// kDepth and kTransientLocal are read from kQos, for the code that needs only them.
#define DFC_TOPIC_TRAITS_COMMON             \
  static constexpr int kDepth = kQos.depth; \
  static constexpr bool kTransientLocal = kQos.durability == Durability::kTransientLocal;

template <>
struct TopicTraits<PolicyWeights> {
  static constexpr const char* kTopic = "dfc_policy";
  static constexpr TopicQos kQos{
      .durability = Durability::kTransientLocal, .depth = 1, .max_blocking = kPolicyBlocking};
  DFC_TOPIC_TRAITS_COMMON
  static std::string Key(const PolicyWeights& m) { return std::to_string(m.policy_id); }
};
template <>
struct TopicTraits<TransitionBatch> {
  static constexpr const char* kTopic = "dfc_transitions";
  static constexpr TopicQos kQos{
      .durability = Durability::kVolatile, .depth = 256, .max_blocking = kStreamBlocking};
  DFC_TOPIC_TRAITS_COMMON
  static std::string Key(const TransitionBatch& m) { return std::to_string(m.actor_id); }
};
template <>
struct TopicTraits<SampleRequest> {
  static constexpr const char* kTopic = "dfc_sample_request";
  static constexpr TopicQos kQos{
      .durability = Durability::kVolatile, .depth = 16, .max_blocking = kStreamBlocking};
  DFC_TOPIC_TRAITS_COMMON
  static std::string Key(const SampleRequest& m) { return std::to_string(m.learner_id); }
};
template <>
struct TopicTraits<SampleBatch> {
  static constexpr const char* kTopic = "dfc_sample_batch";
  static constexpr TopicQos kQos{
      .durability = Durability::kVolatile, .depth = 8, .max_blocking = kStreamBlocking};
  DFC_TOPIC_TRAITS_COMMON
  static std::string Key(const SampleBatch& m) { return std::to_string(m.learner_id); }
};
template <>
struct TopicTraits<ProcessStatus> {
  static constexpr const char* kTopic = "dfc_status";
  static constexpr TopicQos kQos{
      .durability = Durability::kTransientLocal, .depth = 1, .max_blocking = kStateBlocking};
  DFC_TOPIC_TRAITS_COMMON
  static std::string Key(const ProcessStatus& m) { return m.role + "/" + std::to_string(m.id); }
};
template <>
struct TopicTraits<Control> {
  static constexpr const char* kTopic = "dfc_control";
  static constexpr TopicQos kQos{
      .durability = Durability::kTransientLocal, .depth = 1, .max_blocking = kStateBlocking};
  DFC_TOPIC_TRAITS_COMMON
  static std::string Key(const Control& m) { return std::to_string(m.channel); }
};
template <>
struct TopicTraits<EvalRequest> {
  static constexpr const char* kTopic = "dfc_eval_request";
  static constexpr TopicQos kQos{
      .durability = Durability::kTransientLocal, .depth = 1, .max_blocking = kStateBlocking};
  DFC_TOPIC_TRAITS_COMMON
  static std::string Key(const EvalRequest& m) { return std::to_string(m.channel); }
};
template <>
struct TopicTraits<EvalResult> {
  static constexpr const char* kTopic = "dfc_eval_result";
  static constexpr TopicQos kQos{
      .durability = Durability::kVolatile, .depth = 16, .max_blocking = kStreamBlocking};
  DFC_TOPIC_TRAITS_COMMON
  static std::string Key(const EvalResult& m) { return std::to_string(m.actor_id); }
};

// One sample per replay with every stream's durable watermark: the newest is all an actor needs,
// and a late-joining actor (or one restarted) gets it at once.
template <>
struct TopicTraits<ReplayAck> {
  static constexpr const char* kTopic = "dfc_replay_ack";
  static constexpr TopicQos kQos{
      .durability = Durability::kTransientLocal, .depth = 1, .max_blocking = kStateBlocking};
  DFC_TOPIC_TRAITS_COMMON
  static std::string Key(const ReplayAck& m) { return std::to_string(m.replay_id); }
};

#undef DFC_TOPIC_TRAITS_COMMON

}  // namespace dfc::transport
