// SequenceStreams: the replay's per-(actor, incarnation) sequence state — which batches of each
// actor's stream it holds, which are still missing, and which of them are durable (in the
// write-ahead log's fsynced prefix or in a snapshot). docs/architecture.md, "Nothing lost on
// kill -9".
//
// Each stream keeps next_seq (the highest seq seen + 1) and the seqs below it that never came
// (sorted, disjoint ranges; at most kMaxMissing per stream, the oldest forgotten past that and
// counted). A seq in the missing set is accepted (it fills the gap: an actor re-sending after a
// replay restart sends older seqs after newer ones); any other seq below next_seq is a duplicate.
// The first batch of a stream the replay has never seen sets its baseline (nothing below it is
// missing: a replay that lost its state cannot know what came before); a new incarnation of a
// known actor starts at 0, so its seqs below its first are missing. Only an actor's newest
// incarnation accepts batches (an older one is a stale process), but the older streams are kept,
// so that the set of held keys can be listed and snapshotted.
//
// Durability: a batch accepted with a log LSN is pending until MarkDurable(lsn) covers it. A
// stream's durable_seq is the largest s such that every seq <= s is held and durable.
//
// Thread-safety: none; the replay's thread owns it.
#pragma once

#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include "common/status.h"
#include "common/transport/messages.h"
#include "replay/snapshot.pb.h"

namespace dfc::replay {

struct StreamKey {
  std::uint32_t actor_id = 0;
  std::uint32_t incarnation = 0;
  bool operator<(const StreamKey& o) const {
    return actor_id != o.actor_id ? actor_id < o.actor_id : incarnation < o.incarnation;
  }
  bool operator==(const StreamKey& o) const = default;
};

// What a batch's (actor, incarnation, seq) is to the streams, before it is accepted.
struct SeqVerdict {
  enum Kind { kNext, kFill, kDuplicate, kStale } kind = kNext;
  std::uint64_t skipped = 0;             // kNext: seqs jumped over (they become missing)
  bool new_incarnation = false;          // kNext: supersedes an older incarnation of a known actor
  std::uint32_t newest_incarnation = 0;  // kStale: the incarnation that superseded it
};

class SequenceStreams {
 public:
  static constexpr std::uint64_t kMaxMissing = 4096;

  struct Stream {
    std::uint64_t next_seq = 0;  // highest seq seen + 1
    // Missing seqs below next_seq as [first, end) ranges, ascending, disjoint.
    std::vector<std::pair<std::uint64_t, std::uint64_t>> missing;
    std::uint64_t missing_count = 0;
    std::int64_t rows = 0;  // transitions accepted
    // (lsn, seq) of accepted batches not yet durable, in LSN order.
    std::vector<std::pair<std::uint64_t, std::uint64_t>> pending;
  };

  // Classifies without changing anything (the caller logs the batch before accepting it).
  SeqVerdict Check(std::uint32_t actor_id, std::uint32_t incarnation, std::uint64_t seq) const;
  // Records the batch (its verdict from Check, which must not be kDuplicate or kStale). lsn 0:
  // no log (the batch is held, never durable until a snapshot covers it: MarkDurable).
  void Accept(const SeqVerdict& verdict, std::uint32_t actor_id, std::uint32_t incarnation,
              std::uint64_t seq, int rows, std::uint64_t lsn);
  // Every batch with LSN <= lsn is durable.
  void MarkDurable(std::uint64_t lsn);
  // Everything held is durable (a snapshot covers it).
  void MarkAllDurable();

  // Seqs that are missing now, summed over the streams, and those forgotten past kMaxMissing.
  std::uint64_t missing() const;
  std::uint64_t forgotten() const { return forgotten_; }
  const std::map<StreamKey, Stream>& streams() const { return streams_; }

  // One entry per stream (in key order; `entries` is resized, its capacity kept). durable_seq
  // counts pending batches as not durable; with `log` false (no write-ahead log), durable_seq is
  // the contiguous ingested watermark.
  void FillAck(bool log, std::vector<transport::AckEntry>& entries) const;

  // The snapshot's part (replay/snapshot.proto: SequenceState), and back. FromProto replaces the
  // state and errors on ranges that do not add up (naming the stream).
  void ToProto(SequenceState& out) const;
  Status FromProto(const SequenceState& in);

 private:
  void Forget(Stream& s);

  std::map<StreamKey, Stream> streams_;
  std::map<std::uint32_t, std::uint32_t> newest_;  // actor_id -> its newest incarnation
  std::uint64_t forgotten_ = 0;
};

}  // namespace dfc::replay
