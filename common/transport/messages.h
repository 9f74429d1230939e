// The messages dfc's processes exchange, as plain C++ values: what the learner, actors and replay
// server code sees. common/dds converts them to and from the IDL types (idl/dfc.idl) and is the
// only code that knows DDS; the in-process transports (in_process.h) pass them directly.
//
// Every message that carries data carries its dims and a checksum; Validate* says what is wrong
// with one that does not add up (a receiver counts and drops it, never crashes on it).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "common/column_row.h"
#include "common/columns.h"
#include "common/policy_kind.h"
#include "common/status.h"

namespace dfc::transport {

// The acting policy's weights (nn::Mlp's flat layout for the network below: its kind, dims,
// hidden widths and LayerNorm; actor/learned_policy.h builds it).
struct PolicyWeights {
  std::uint32_t policy_id = 0;
  std::int64_t version = 0;  // the learner step; strictly increasing across restarts
  std::uint32_t layout_id = 0;
  PolicyKind kind = PolicyKind::kOneStep;
  int obs_dim = 0;
  int action_dim = 0;
  std::vector<int> hidden;
  bool layer_norm = false;
  // The std of the Gaussian noise actors add while collecting: the run's resolved
  // agent.exploration_noise (learner::ExplorationNoise). An actor given no noise of its own acts
  // with this one (actor/actor_process.h). Not part of the layout; part of the checksum.
  double exploration_noise = 0;
  // The run's agent.matmul_precision as nn::MatmulPrecision's value (0 fp32, 1 bf16_inference):
  // what the actors' policy forward runs in, unless `dfc actor --matmul-precision` says otherwise.
  // Part of the checksum (it changes every action).
  std::uint32_t matmul_precision = 0;
  // The learner's kernel set and effective precision (nn::DescribePrecision), for the actors'
  // mismatch warning. Informational: not in the checksum.
  std::string learner_precision;
  // Crc32 of the weights' bytes, then of exploration_noise's, then of matmul_precision's
  std::uint32_t checksum = 0;
  std::vector<float> weights;
};

// Hash of the network layout: actors refuse weights whose layout differs from theirs. A kind
// other than one-step enters the hash, so the one-step ids are the ones of earlier versions.
std::uint32_t PolicyLayoutId(PolicyKind kind, int obs_dim, int action_dim,
                             const std::vector<int>& hidden, bool layer_norm);
// Fills layout_id and checksum from the other fields.
void Seal(PolicyWeights& w);
// OK, or what is wrong: layout id, checksum, non-finite values, sizes, an exploration noise
// that is not a std (negative or not finite), a matmul precision this dfc does not know.
Status Validate(const PolicyWeights& w, std::size_t expected_weights);

// Transitions from one actor, row-major columns.
// The columns of the two batches below (common/columns.h), as vectors.
#define DFC_TRANSPORT_COLUMN(name, width) std::vector<float> name;

struct TransitionBatch {
  std::uint32_t actor_id = 0;
  std::uint32_t incarnation = 0;
  std::uint64_t seq = 0;
  std::int64_t policy_version = 0;
  int obs_dim = 0;
  int action_dim = 0;
  int rows = 0;
  DFC_TRANSITION_COLUMNS(DFC_TRANSPORT_COLUMN)
  std::uint32_t checksum = 0;

  void Clear();  // rows = 0, columns emptied (capacity kept)
  // Appends one row: each column's value, or its obs_dim / action_dim floats
  // (common/column_row.h). Allocates only past the capacity reserved.
  // Name the members (designated initialisers): positions shift when a column joins the list.
  void Append(const TransitionRow& row);
};
void Seal(TransitionBatch& b);
// OK, or what is wrong: dims against the receiver's, column sizes, checksum, NaN / Inf, masks and
// terminals outside {0, 1}.
Status Validate(const TransitionBatch& b, int obs_dim, int action_dim);

// A sampled batch for the learner (no terminals: the learner does not need them).
struct SampleBatch {
  std::uint32_t learner_id = 0;
  std::uint64_t seq = 0;
  int obs_dim = 0;
  int action_dim = 0;
  int rows = 0;
  DFC_SAMPLE_COLUMNS(DFC_TRANSPORT_COLUMN)
#undef DFC_TRANSPORT_COLUMN
  std::uint32_t checksum = 0;
};
void Seal(SampleBatch& b);
Status Validate(const SampleBatch& b, int obs_dim, int action_dim, int rows);

// Credits: the learner asks for `credits` more batches. online = the learner is in its online
// phase, where the replay's rate limiter holds samples to inserts (offline: no limit).
struct SampleRequest {
  std::uint32_t learner_id = 0;
  std::uint64_t request_seq = 0;
  int credits = 0;
  int batch_size = 0;
  bool online = false;
};

// A process's state for `dfc monitor` and DDS tools.
struct ProcessStatus {
  std::string role;  // replay | learner | actor | launcher
  std::uint32_t id = 0;
  std::uint32_t incarnation = 0;
  std::string host;
  int pid = 0;
  std::string state;  // starting | running | paused | waiting | stopping | stopped | failed
  std::int64_t steps = 0;
  std::int64_t policy_version = 0;
  double time_s = 0;
  std::vector<std::pair<std::string, double>> metrics;  // at most 64, names < 48 chars
  std::string last_error;
};

enum class Command { kNone, kPause, kResume, kStop, kCheckpoint };

struct Control {
  std::uint32_t channel = 0;
  std::uint64_t generation = 0;
  Command command = Command::kNone;
};

struct EvalRequest {
  std::uint32_t channel = 0;
  std::uint64_t request_id = 0;
  std::int64_t min_policy_version = 0;
  int episodes = 0;
  std::uint64_t seed = 0;
};

struct EvalResult {
  std::uint32_t actor_id = 0;
  std::uint64_t request_id = 0;
  std::int64_t policy_version = 0;
  int episodes = 0;
  int successes = 0;
  double return_sum = 0;
  double return_sq_sum = 0;
  double length_sum = 0;
};

// The replay's acknowledgement (docs/architecture.md, "Nothing lost on kill -9"): for each
// (actor, incarnation) stream it holds, the highest sequence number that is durable — fsynced in
// its write-ahead log, or in a snapshot — so a replay killed now and restarted still has it
// (with the log off: every seq ingested, which a kill loses). `epoch` is drawn at random by
// each replay incarnation: an actor that sees a new epoch re-sends the batches it keeps after the
// new ack (actor/actor_process.h); a replay's ack never goes back within one epoch.
struct AckEntry {
  std::uint32_t actor_id = 0;
  std::uint32_t incarnation = 0;
  // Every seq <= durable_seq is durable (-1: none yet). A gap holds it back: an actor re-sends
  // what it keeps above it.
  std::int64_t durable_seq = -1;
  // The highest seq ingested (durable or not; -1: none): what an actor's insert-budget
  // accounting counts as arrived (actor/actor_process.h).
  std::int64_t ingested_seq = -1;
};
struct ReplayAck {
  std::uint32_t replay_id = 0;
  std::uint64_t epoch = 0;
  bool durable = true;  // false: the replay runs without a log (acks say "ingested")
  std::vector<AckEntry> entries;
};

}  // namespace dfc::transport
