// IdlTraits<T>: for each plain message type of common/transport, its idlc-generated struct and
// topic descriptor: what the generic endpoints (endpoints.h) need besides the topic's name and QoS
// (transport::TopicTraits<T>, qos.h). Expanded from DFC_TOPICS, whose third column names the
// struct, so a topic added there has its IdlTraits without a line here.
#pragma once

#include <dds/dds.h>

#include "common/transport/messages.h"
#include "common/transport/topic_traits.h"
#include "idl/dfc.h"

namespace dfc::dds {

template <typename T>
struct IdlTraits;

#define DFC_IDL_TRAITS(Type, Name, IdlType)                                       \
  template <>                                                                     \
  struct IdlTraits<transport::Type> {                                             \
    using Sample = IdlType;                                                       \
    static const dds_topic_descriptor_t* Descriptor() { return &IdlType##_desc; } \
  };
DFC_TOPICS(DFC_IDL_TRAITS)
#undef DFC_IDL_TRAITS

}  // namespace dfc::dds
