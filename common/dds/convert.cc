#include "common/dds/convert.h"

#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "common/check.h"

namespace dfc::dds {
namespace {

// A sequence that borrows `v`'s storage: nothing is copied and Cyclone never frees it.
template <typename Seq, typename V>
Seq Borrow(const std::vector<V>& v) {
  DFC_CHECK(v.size() <= std::numeric_limits<std::uint32_t>::max())
      << v.size() << " values do not fit one DDS sequence";
  Seq s{};
  s._maximum = s._length = static_cast<std::uint32_t>(v.size());
  s._buffer = const_cast<V*>(v.data());
  s._release = false;
  return s;
}

template <typename Seq, typename V>
void CopyOut(const Seq& s, std::vector<V>& v) {
  if (s._length == 0) {
    v.clear();
    return;
  }
  v.assign(s._buffer, s._buffer + s._length);
}

template <std::size_t N>
std::string FromBounded(const char (&text)[N]) {
  return std::string(text, strnlen(text, N));
}

dfc_msg_Command ToIdl(transport::Command c) {
  switch (c) {
    case transport::Command::kNone:
      return dfc_msg_CMD_NONE;
    case transport::Command::kPause:
      return dfc_msg_CMD_PAUSE;
    case transport::Command::kResume:
      return dfc_msg_CMD_RESUME;
    case transport::Command::kStop:
      return dfc_msg_CMD_STOP;
    case transport::Command::kCheckpoint:
      return dfc_msg_CMD_CHECKPOINT;
  }
  return dfc_msg_CMD_NONE;
}

transport::Command FromIdl(dfc_msg_Command c) {
  switch (c) {
    case dfc_msg_CMD_NONE:
      return transport::Command::kNone;
    case dfc_msg_CMD_PAUSE:
      return transport::Command::kPause;
    case dfc_msg_CMD_RESUME:
      return transport::Command::kResume;
    case dfc_msg_CMD_STOP:
      return transport::Command::kStop;
    case dfc_msg_CMD_CHECKPOINT:
      return transport::Command::kCheckpoint;
  }
  return transport::Command::kNone;  // a value from a newer peer: do nothing
}

}  // namespace

void CopyBounded(const std::string& text, char* out, std::size_t capacity) {
  DFC_CHECK(capacity >= 1);
  std::size_t n = std::min(text.size(), capacity - 1);
  // Back off over continuation bytes (10xxxxxx) so the cut falls before a character's first byte.
  if (n < text.size()) {
    while (n > 0 && (static_cast<unsigned char>(text[n]) & 0xC0u) == 0x80u) --n;
  }
  std::memcpy(out, text.data(), n);
  out[n] = '\0';
}

dfc_msg_PolicyWeights ToIdl(const transport::PolicyWeights& m) {
  dfc_msg_PolicyWeights s{};
  s.policy_id = m.policy_id;
  s.version = m.version;
  s.layout_id = m.layout_id;
  s.policy_kind = static_cast<std::uint32_t>(m.kind);
  s.obs_dim = m.obs_dim;
  s.action_dim = m.action_dim;
  s.hidden = Borrow<dds_sequence_int32>(m.hidden);
  s.layer_norm = m.layer_norm;
  s.exploration_noise = m.exploration_noise;
  s.matmul_precision = m.matmul_precision;
  CopyBounded(m.learner_precision, s.learner_precision, sizeof(s.learner_precision));
  s.checksum = m.checksum;
  s.weights = Borrow<dds_sequence_float>(m.weights);
  return s;
}

void FromIdl(const dfc_msg_PolicyWeights& s, transport::PolicyWeights& m) {
  m.policy_id = s.policy_id;
  m.version = s.version;
  m.layout_id = s.layout_id;
  m.kind = static_cast<PolicyKind>(s.policy_kind);
  m.obs_dim = s.obs_dim;
  m.action_dim = s.action_dim;
  CopyOut(s.hidden, m.hidden);
  m.layer_norm = s.layer_norm;
  m.exploration_noise = s.exploration_noise;
  m.matmul_precision = s.matmul_precision;
  m.learner_precision = FromBounded(s.learner_precision);
  m.checksum = s.checksum;
  CopyOut(s.weights, m.weights);
}

// The batches' columns (common/columns.h): the IDL members have the same names.
#define DFC_BORROW_COLUMN(name, width) s.name = Borrow<dds_sequence_float>(m.name);
#define DFC_COPY_OUT_COLUMN(name, width) CopyOut(s.name, m.name);

dfc_msg_TransitionBatch ToIdl(const transport::TransitionBatch& m) {
  dfc_msg_TransitionBatch s{};
  s.actor_id = m.actor_id;
  s.incarnation = m.incarnation;
  s.seq = m.seq;
  s.policy_version = m.policy_version;
  s.obs_dim = m.obs_dim;
  s.action_dim = m.action_dim;
  s.rows = m.rows;
  DFC_TRANSITION_COLUMNS(DFC_BORROW_COLUMN)
  s.checksum = m.checksum;
  return s;
}

void FromIdl(const dfc_msg_TransitionBatch& s, transport::TransitionBatch& m) {
  m.actor_id = s.actor_id;
  m.incarnation = s.incarnation;
  m.seq = s.seq;
  m.policy_version = s.policy_version;
  m.obs_dim = s.obs_dim;
  m.action_dim = s.action_dim;
  m.rows = s.rows;
  DFC_TRANSITION_COLUMNS(DFC_COPY_OUT_COLUMN)
  m.checksum = s.checksum;
}

dfc_msg_SampleRequest ToIdl(const transport::SampleRequest& m) {
  return {.learner_id = m.learner_id,
          .request_seq = m.request_seq,
          .credits = m.credits,
          .batch_size = m.batch_size,
          .online = m.online};
}

void FromIdl(const dfc_msg_SampleRequest& s, transport::SampleRequest& m) {
  m = {.learner_id = s.learner_id,
       .request_seq = s.request_seq,
       .credits = s.credits,
       .batch_size = s.batch_size,
       .online = s.online};
}

dfc_msg_SampleBatch ToIdl(const transport::SampleBatch& m) {
  dfc_msg_SampleBatch s{};
  s.learner_id = m.learner_id;
  s.seq = m.seq;
  s.obs_dim = m.obs_dim;
  s.action_dim = m.action_dim;
  s.rows = m.rows;
  DFC_SAMPLE_COLUMNS(DFC_BORROW_COLUMN)
  s.checksum = m.checksum;
  return s;
}

void FromIdl(const dfc_msg_SampleBatch& s, transport::SampleBatch& m) {
  m.learner_id = s.learner_id;
  m.seq = s.seq;
  m.obs_dim = s.obs_dim;
  m.action_dim = s.action_dim;
  m.rows = s.rows;
  DFC_SAMPLE_COLUMNS(DFC_COPY_OUT_COLUMN)
  m.checksum = s.checksum;
}

dfc_msg_Status ToIdl(const transport::ProcessStatus& m, MetricScratch& metrics) {
  dfc_msg_Status s{};
  CopyBounded(m.role, s.role, sizeof(s.role));
  s.id = m.id;
  s.incarnation = m.incarnation;
  CopyBounded(m.host, s.host, sizeof(s.host));
  s.pid = m.pid;
  CopyBounded(m.state, s.state, sizeof(s.state));
  s.steps = m.steps;
  s.policy_version = m.policy_version;
  s.time_s = m.time_s;
  const std::size_t n = std::min(m.metrics.size(), kMaxStatusMetrics);
  for (std::size_t i = 0; i < n; ++i) {
    CopyBounded(m.metrics[i].first, metrics[i].name, sizeof(metrics[i].name));
    metrics[i].value = m.metrics[i].second;
  }
  s.metrics._maximum = s.metrics._length = static_cast<std::uint32_t>(n);
  s.metrics._buffer = metrics.data();
  s.metrics._release = false;
  CopyBounded(m.last_error, s.last_error, sizeof(s.last_error));
  return s;
}

void FromIdl(const dfc_msg_Status& s, transport::ProcessStatus& m) {
  m.role = FromBounded(s.role);
  m.id = s.id;
  m.incarnation = s.incarnation;
  m.host = FromBounded(s.host);
  m.pid = s.pid;
  m.state = FromBounded(s.state);
  m.steps = s.steps;
  m.policy_version = s.policy_version;
  m.time_s = s.time_s;
  m.metrics.clear();
  for (std::uint32_t i = 0; i < s.metrics._length; ++i) {
    m.metrics.emplace_back(FromBounded(s.metrics._buffer[i].name), s.metrics._buffer[i].value);
  }
  m.last_error = FromBounded(s.last_error);
}

dfc_msg_Control ToIdl(const transport::Control& m) {
  return {.channel = m.channel, .generation = m.generation, .command = ToIdl(m.command)};
}

void FromIdl(const dfc_msg_Control& s, transport::Control& m) {
  m = {.channel = s.channel, .generation = s.generation, .command = FromIdl(s.command)};
}

dfc_msg_EvalRequest ToIdl(const transport::EvalRequest& m) {
  return {.channel = m.channel,
          .request_id = m.request_id,
          .min_policy_version = m.min_policy_version,
          .episodes = m.episodes,
          .seed = m.seed};
}

void FromIdl(const dfc_msg_EvalRequest& s, transport::EvalRequest& m) {
  m = {.channel = s.channel,
       .request_id = s.request_id,
       .min_policy_version = s.min_policy_version,
       .episodes = s.episodes,
       .seed = s.seed};
}

dfc_msg_EvalResult ToIdl(const transport::EvalResult& m) {
  return {.actor_id = m.actor_id,
          .request_id = m.request_id,
          .policy_version = m.policy_version,
          .episodes = m.episodes,
          .successes = m.successes,
          .return_sum = m.return_sum,
          .return_sq_sum = m.return_sq_sum,
          .length_sum = m.length_sum};
}

void FromIdl(const dfc_msg_EvalResult& s, transport::EvalResult& m) {
  m = {.actor_id = s.actor_id,
       .request_id = s.request_id,
       .policy_version = s.policy_version,
       .episodes = s.episodes,
       .successes = s.successes,
       .return_sum = s.return_sum,
       .return_sq_sum = s.return_sq_sum,
       .length_sum = s.length_sum};
}

dfc_msg_ReplayAck ToIdl(const transport::ReplayAck& m, std::vector<dfc_msg_AckEntry>& entries) {
  entries.resize(m.entries.size());
  for (std::size_t i = 0; i < m.entries.size(); ++i) {
    entries[i] = {.actor_id = m.entries[i].actor_id,
                  .incarnation = m.entries[i].incarnation,
                  .durable_seq = m.entries[i].durable_seq,
                  .ingested_seq = m.entries[i].ingested_seq};
  }
  dfc_msg_ReplayAck s{};
  s.replay_id = m.replay_id;
  s.epoch = m.epoch;
  s.durable = m.durable;
  s.entries._maximum = s.entries._length = static_cast<std::uint32_t>(entries.size());
  s.entries._buffer = entries.data();
  s.entries._release = false;
  return s;
}

void FromIdl(const dfc_msg_ReplayAck& s, transport::ReplayAck& m) {
  m.replay_id = s.replay_id;
  m.epoch = s.epoch;
  m.durable = s.durable;
  m.entries.resize(s.entries._length);
  for (std::uint32_t i = 0; i < s.entries._length; ++i) {
    const dfc_msg_AckEntry& e = s.entries._buffer[i];
    m.entries[i] = {.actor_id = e.actor_id,
                    .incarnation = e.incarnation,
                    .durable_seq = e.durable_seq,
                    .ingested_seq = e.ingested_seq};
  }
}

}  // namespace dfc::dds
