// The topics, once. DFC_TOPICS lists every message type with the name of its Bus factories
// (Name##Publisher / Name##Subscriber): Bus, InProcessBus and DdsBus expand it, so a new topic is
// one line there, its TopicTraits below, its IdlTraits (common/dds/idl_traits.h) and its IDL.
// TopicTraits<T>: each message type's topic name, history depth per key, durability and key, the
// one table both Bus implementations read (bus.h documents the semantics).
#pragma once

#include <cstdint>
#include <string>

#include "common/transport/messages.h"

#define DFC_TOPICS(X)             \
  X(PolicyWeights, Policy)        \
  X(TransitionBatch, Transition)  \
  X(SampleRequest, SampleRequest) \
  X(SampleBatch, SampleBatch)     \
  X(ProcessStatus, Status)        \
  X(Control, Control)             \
  X(EvalRequest, EvalRequest)     \
  X(EvalResult, EvalResult)

namespace dfc::transport {

template <typename T>
struct TopicTraits;

template <>
struct TopicTraits<PolicyWeights> {
  static constexpr const char* kTopic = "dfc_policy";
  static constexpr int kDepth = 1;
  static constexpr bool kTransientLocal = true;
  static std::string Key(const PolicyWeights& m) { return std::to_string(m.policy_id); }
};
template <>
struct TopicTraits<TransitionBatch> {
  static constexpr const char* kTopic = "dfc_transitions";
  static constexpr int kDepth = 256;
  static constexpr bool kTransientLocal = false;
  static std::string Key(const TransitionBatch& m) { return std::to_string(m.actor_id); }
};
template <>
struct TopicTraits<SampleRequest> {
  static constexpr const char* kTopic = "dfc_sample_request";
  static constexpr int kDepth = 16;
  static constexpr bool kTransientLocal = false;
  static std::string Key(const SampleRequest& m) { return std::to_string(m.learner_id); }
};
template <>
struct TopicTraits<SampleBatch> {
  static constexpr const char* kTopic = "dfc_sample_batch";
  static constexpr int kDepth = 8;
  static constexpr bool kTransientLocal = false;
  static std::string Key(const SampleBatch& m) { return std::to_string(m.learner_id); }
};
template <>
struct TopicTraits<ProcessStatus> {
  static constexpr const char* kTopic = "dfc_status";
  static constexpr int kDepth = 1;
  static constexpr bool kTransientLocal = true;
  static std::string Key(const ProcessStatus& m) { return m.role + "/" + std::to_string(m.id); }
};
template <>
struct TopicTraits<Control> {
  static constexpr const char* kTopic = "dfc_control";
  static constexpr int kDepth = 1;
  static constexpr bool kTransientLocal = true;
  static std::string Key(const Control& m) { return std::to_string(m.channel); }
};
template <>
struct TopicTraits<EvalRequest> {
  static constexpr const char* kTopic = "dfc_eval_request";
  static constexpr int kDepth = 1;
  static constexpr bool kTransientLocal = true;
  static std::string Key(const EvalRequest& m) { return std::to_string(m.channel); }
};
template <>
struct TopicTraits<EvalResult> {
  static constexpr const char* kTopic = "dfc_eval_result";
  static constexpr int kDepth = 16;
  static constexpr bool kTransientLocal = false;
  static std::string Key(const EvalResult& m) { return std::to_string(m.actor_id); }
};

}  // namespace dfc::transport
