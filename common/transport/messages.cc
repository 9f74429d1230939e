#include "common/transport/messages.h"

#include <cmath>
#include <cstring>

#include "common/crc32.h"

namespace dfc::transport {
namespace {

std::uint32_t Mix(std::uint32_t h, std::uint32_t v) {
  // FNV-1a over the value's bytes: stable across builds and platforms.
  for (int i = 0; i < 4; ++i) {
    h ^= (v >> (8 * i)) & 0xFFu;
    h *= 16777619u;
  }
  return h;
}

std::uint32_t ColumnsCrc(const std::vector<const std::vector<float>*>& columns) {
  uLong crc = crc32_z(0L, Z_NULL, 0);
  for (const auto* c : columns) {
    crc = crc32_z(crc, reinterpret_cast<const Bytef*>(c->data()), c->size() * sizeof(float));
  }
  return static_cast<std::uint32_t>(crc);
}

Status CheckColumn(const char* what, const char* name, const std::vector<float>& column,
                   std::size_t expected) {
  if (column.size() != expected) {
    return Status::Error(std::string(what) + ": column " + name + " has " +
                         std::to_string(column.size()) + " values, expected " +
                         std::to_string(expected));
  }
  for (std::size_t i = 0; i < column.size(); ++i) {
    if (!std::isfinite(column[i])) {
      return Status::Error(std::string(what) + ": column " + name + " value " + std::to_string(i) +
                           " is not finite");
    }
  }
  return Status::Ok();
}

Status CheckBinary(const char* what, const char* name, const std::vector<float>& column) {
  for (float v : column) {
    if (v != 0.0f && v != 1.0f) {
      return Status::Error(std::string(what) + ": column " + name + " holds " + std::to_string(v) +
                           " (only 0 and 1 are allowed)");
    }
  }
  return Status::Ok();
}

ColumnDims Dims(int obs_dim, int action_dim) {
  return {.obs = static_cast<std::size_t>(obs_dim), .action = static_cast<std::size_t>(action_dim)};
}

// Expansions of the column lists (common/columns.h) over a batch `b`: its columns' addresses,
// in order, and one size / finiteness check per column (n rows, `dims` widths, `what` names
// the batch).
#define DFC_ADDRESS(name, width) &b.name,
#define DFC_CHECK_COLUMN(name, width) \
  DFC_RETURN_IF_ERROR(CheckColumn(what.c_str(), #name, b.name, n* dims.width));

}  // namespace

std::uint32_t PolicyLayoutId(PolicyKind kind, int obs_dim, int action_dim,
                             const std::vector<int>& hidden, bool layer_norm) {
  std::uint32_t h = 2166136261u;
  if (kind != PolicyKind::kOneStep) h = Mix(h, 0x4B494E44u ^ static_cast<std::uint32_t>(kind));
  h = Mix(h, static_cast<std::uint32_t>(obs_dim));
  h = Mix(h, static_cast<std::uint32_t>(action_dim));
  h = Mix(h, static_cast<std::uint32_t>(hidden.size()));
  for (int w : hidden) h = Mix(h, static_cast<std::uint32_t>(w));
  return Mix(h, layer_norm ? 1u : 0u);
}

namespace {

// The weights' bytes, then the noise's and the precision's: a corrupted noise or precision would
// change every action an actor takes as surely as a corrupted weight, so the checksum guards all.
std::uint32_t PolicyChecksum(const PolicyWeights& w) {
  uLong crc = crc32_z(0L, Z_NULL, 0);
  crc = crc32_z(crc, reinterpret_cast<const Bytef*>(w.weights.data()),
                w.weights.size() * sizeof(float));
  crc = crc32_z(crc, reinterpret_cast<const Bytef*>(&w.exploration_noise),
                sizeof(w.exploration_noise));
  crc =
      crc32_z(crc, reinterpret_cast<const Bytef*>(&w.matmul_precision), sizeof(w.matmul_precision));
  return static_cast<std::uint32_t>(crc);
}

}  // namespace

void Seal(PolicyWeights& w) {
  w.layout_id = PolicyLayoutId(w.kind, w.obs_dim, w.action_dim, w.hidden, w.layer_norm);
  w.checksum = PolicyChecksum(w);
}

Status Validate(const PolicyWeights& w, std::size_t expected_weights) {
  if (w.layout_id != PolicyLayoutId(w.kind, w.obs_dim, w.action_dim, w.hidden, w.layer_norm)) {
    return Status::Error("policy weights v" + std::to_string(w.version) +
                         ": layout id does not match its dims");
  }
  if (w.kind != PolicyKind::kOneStep && w.kind != PolicyKind::kGaussian) {
    return Status::Error("policy weights v" + std::to_string(w.version) + ": unknown policy kind " +
                         std::to_string(static_cast<std::uint32_t>(w.kind)) +
                         " (this dfc knows 0 one-step and 1 gaussian: update it)");
  }
  if (w.weights.size() != expected_weights) {
    return Status::Error("policy weights v" + std::to_string(w.version) + ": " +
                         std::to_string(w.weights.size()) + " values, the network has " +
                         std::to_string(expected_weights));
  }
  if (PolicyChecksum(w) != w.checksum) {
    return Status::Error("policy weights v" + std::to_string(w.version) + ": checksum mismatch");
  }
  if (!std::isfinite(w.exploration_noise) || w.exploration_noise < 0) {
    return Status::Error("policy weights v" + std::to_string(w.version) + ": exploration noise " +
                         std::to_string(w.exploration_noise) +
                         " is not a std (>= 0); the learner's agent.exploration_noise is wrong");
  }
  if (w.matmul_precision > 1) {
    return Status::Error("policy weights v" + std::to_string(w.version) + ": matmul precision " +
                         std::to_string(w.matmul_precision) +
                         " unknown (this dfc knows 0 fp32 and 1 bf16_inference: update it)");
  }
  return CheckColumn("policy weights", "weights", w.weights, expected_weights);
}

void TransitionBatch::Clear() {
  rows = 0;
#define DFC_CLEAR(name, width) name.clear();
  DFC_TRANSITION_COLUMNS(DFC_CLEAR)
#undef DFC_CLEAR
}

void TransitionBatch::Append(const TransitionRow& row) {
  const ColumnDims dims = Dims(obs_dim, action_dim);
#define DFC_APPEND(name, width) AppendRow(row.name, name, dims.width);
  DFC_TRANSITION_COLUMNS(DFC_APPEND)
#undef DFC_APPEND
  ++rows;
}

void Seal(TransitionBatch& b) { b.checksum = ColumnsCrc({DFC_TRANSITION_COLUMNS(DFC_ADDRESS)}); }

Status Validate(const TransitionBatch& b, int obs_dim, int action_dim) {
  const std::string what =
      "transitions from actor " + std::to_string(b.actor_id) + " seq " + std::to_string(b.seq);
  if (b.obs_dim != obs_dim || b.action_dim != action_dim) {
    return Status::Error(what + ": dims obs " + std::to_string(b.obs_dim) + ", action " +
                         std::to_string(b.action_dim) + "; this run has " +
                         std::to_string(obs_dim) + " and " + std::to_string(action_dim));
  }
  if (b.rows <= 0) return Status::Error(what + ": no rows");
  const std::size_t n = static_cast<std::size_t>(b.rows);
  const ColumnDims dims = Dims(obs_dim, action_dim);
  DFC_TRANSITION_COLUMNS(DFC_CHECK_COLUMN)
  DFC_RETURN_IF_ERROR(CheckBinary(what.c_str(), "masks", b.masks));
  DFC_RETURN_IF_ERROR(CheckBinary(what.c_str(), "terminals", b.terminals));
  const std::uint32_t crc = ColumnsCrc({DFC_TRANSITION_COLUMNS(DFC_ADDRESS)});
  if (crc != b.checksum) return Status::Error(what + ": checksum mismatch");
  return Status::Ok();
}

void Seal(SampleBatch& b) { b.checksum = ColumnsCrc({DFC_SAMPLE_COLUMNS(DFC_ADDRESS)}); }

Status Validate(const SampleBatch& b, int obs_dim, int action_dim, int rows) {
  const std::string what = "sample batch " + std::to_string(b.seq);
  if (b.obs_dim != obs_dim || b.action_dim != action_dim || b.rows != rows) {
    return Status::Error(what + ": shape " + std::to_string(b.rows) + " x (obs " +
                         std::to_string(b.obs_dim) + ", action " + std::to_string(b.action_dim) +
                         "), expected " + std::to_string(rows) + " x (" + std::to_string(obs_dim) +
                         ", " + std::to_string(action_dim) + ")");
  }
  const std::size_t n = static_cast<std::size_t>(rows);
  const ColumnDims dims = Dims(obs_dim, action_dim);
  DFC_SAMPLE_COLUMNS(DFC_CHECK_COLUMN)
  const std::uint32_t crc = ColumnsCrc({DFC_SAMPLE_COLUMNS(DFC_ADDRESS)});
  if (crc != b.checksum) return Status::Error(what + ": checksum mismatch");
  return Status::Ok();
}

}  // namespace dfc::transport
