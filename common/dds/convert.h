// Conversions between the plain messages of common/transport/messages.h and the structs idlc
// generates from idl/dfc.idl (dfc_msg_*), the one place that knows both.
//
// ToIdl builds the struct a writer sends. It copies nothing big: its sequences point into the
// message's vectors (marked not to be released), so it is valid only while the message lives
// unchanged, and dds_write serialises from it at once. Bounded strings (Status's role, host,
// state, last_error, metric names) are cut to their IDL bound at a UTF-8 character boundary, and
// Status keeps its first kMaxStatusMetrics metrics: a message never fails to send for being long.
// FromIdl copies a received struct into a message (vectors resized to the sequence lengths).
#pragma once

#include <dds/dds.h>

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "common/transport/messages.h"
#include "idl/dfc.h"

namespace dfc::dds {

inline constexpr std::size_t kMaxStatusMetrics = 64;  // sequence<Metric, 64>

// Where a Status's metrics are laid out while it is written (the struct points into it).
using MetricScratch = std::array<dfc_msg_Metric, kMaxStatusMetrics>;

dfc_msg_PolicyWeights ToIdl(const transport::PolicyWeights& m);
dfc_msg_TransitionBatch ToIdl(const transport::TransitionBatch& m);
dfc_msg_SampleRequest ToIdl(const transport::SampleRequest& m);
dfc_msg_SampleBatch ToIdl(const transport::SampleBatch& m);
dfc_msg_Status ToIdl(const transport::ProcessStatus& m, MetricScratch& metrics);
dfc_msg_Control ToIdl(const transport::Control& m);
dfc_msg_EvalRequest ToIdl(const transport::EvalRequest& m);
dfc_msg_EvalResult ToIdl(const transport::EvalResult& m);
// The entries' sequence points into `entries` (sized to m.entries), valid while both live.
dfc_msg_ReplayAck ToIdl(const transport::ReplayAck& m, std::vector<dfc_msg_AckEntry>& entries);

void FromIdl(const dfc_msg_PolicyWeights& s, transport::PolicyWeights& m);
void FromIdl(const dfc_msg_TransitionBatch& s, transport::TransitionBatch& m);
void FromIdl(const dfc_msg_SampleRequest& s, transport::SampleRequest& m);
void FromIdl(const dfc_msg_SampleBatch& s, transport::SampleBatch& m);
void FromIdl(const dfc_msg_Status& s, transport::ProcessStatus& m);
void FromIdl(const dfc_msg_Control& s, transport::Control& m);
void FromIdl(const dfc_msg_EvalRequest& s, transport::EvalRequest& m);
void FromIdl(const dfc_msg_EvalResult& s, transport::EvalResult& m);
void FromIdl(const dfc_msg_ReplayAck& s, transport::ReplayAck& m);

// The longest prefix of `text` that fits `capacity - 1` bytes and does not end inside a UTF-8
// character, copied into `out` with its terminating NUL (capacity >= 1).
void CopyBounded(const std::string& text, char* out, std::size_t capacity);

}  // namespace dfc::dds
