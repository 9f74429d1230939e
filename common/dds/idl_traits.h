// IdlTraits<T>: for each plain message type of common/transport, its idlc-generated struct, its
// topic descriptor and its QoS (qos.h): what the generic endpoints (endpoints.h) need to make a
// topic, a writer or a reader for it. Topic names come from transport::TopicTraits<T>.
#pragma once

#include <dds/dds.h>

#include "common/dds/qos.h"
#include "common/transport/messages.h"
#include "idl/dfc.h"

namespace dfc::dds {

template <typename T>
struct IdlTraits;

#define DFC_IDL_TRAITS(Type, IdlType, QosFunction)                                \
  template <>                                                                     \
  struct IdlTraits<transport::Type> {                                             \
    using Sample = IdlType;                                                       \
    static const dds_topic_descriptor_t* Descriptor() { return &IdlType##_desc; } \
    static Qos MakeQos() { return QosFunction(); }                                \
  };

DFC_IDL_TRAITS(PolicyWeights, dfc_msg_PolicyWeights, PolicyQos)
DFC_IDL_TRAITS(TransitionBatch, dfc_msg_TransitionBatch, TransitionQos)
DFC_IDL_TRAITS(SampleRequest, dfc_msg_SampleRequest, SampleRequestQos)
DFC_IDL_TRAITS(SampleBatch, dfc_msg_SampleBatch, SampleBatchQos)
DFC_IDL_TRAITS(ProcessStatus, dfc_msg_Status, StatusQos)
DFC_IDL_TRAITS(Control, dfc_msg_Control, ControlQos)
DFC_IDL_TRAITS(EvalRequest, dfc_msg_EvalRequest, EvalRequestQos)
DFC_IDL_TRAITS(EvalResult, dfc_msg_EvalResult, EvalResultQos)

#undef DFC_IDL_TRAITS

}  // namespace dfc::dds
