#include "replay/sequence_streams.h"

#include <algorithm>
#include <string>

namespace dfc::replay {
namespace {

std::string Name(std::uint32_t actor_id, std::uint32_t incarnation) {
  return "actor " + std::to_string(actor_id) + " incarnation " + std::to_string(incarnation);
}

// The missing range that holds `seq`, or end().
template <typename Ranges>
auto FindRange(Ranges& ranges, std::uint64_t seq) {
  auto it = std::upper_bound(ranges.begin(), ranges.end(), seq,
                             [](std::uint64_t v, const auto& r) { return v < r.first; });
  if (it == ranges.begin()) return ranges.end();
  --it;
  return seq < it->second ? it : ranges.end();
}

}  // namespace

SeqVerdict SequenceStreams::Check(std::uint32_t actor_id, std::uint32_t incarnation,
                                  std::uint64_t seq) const {
  const auto newest = newest_.find(actor_id);
  // Never seen: the batch sets the stream's baseline.
  if (newest == newest_.end()) return {};
  if (incarnation < newest->second) {
    return {.kind = SeqVerdict::kStale, .newest_incarnation = newest->second};
  }
  if (incarnation > newest->second) {
    // A restarted actor numbers from 0: the seqs below its first batch are missing.
    return {.kind = SeqVerdict::kNext, .skipped = seq, .new_incarnation = true};
  }
  const Stream& s = streams_.at({actor_id, incarnation});
  if (seq >= s.next_seq) return {.kind = SeqVerdict::kNext, .skipped = seq - s.next_seq};
  if (FindRange(s.missing, seq) != s.missing.end()) return {.kind = SeqVerdict::kFill};
  return {.kind = SeqVerdict::kDuplicate};
}

void SequenceStreams::Accept(const SeqVerdict& verdict, std::uint32_t actor_id,
                             std::uint32_t incarnation, std::uint64_t seq, int rows,
                             std::uint64_t lsn) {
  Stream& s = streams_[{actor_id, incarnation}];
  std::uint32_t& newest = newest_[actor_id];
  newest = std::max(newest, incarnation);
  if (verdict.kind == SeqVerdict::kNext) {
    if (verdict.skipped > 0) {
      s.missing.emplace_back(seq - verdict.skipped, seq);
      s.missing_count += verdict.skipped;
      Forget(s);
    }
    s.next_seq = seq + 1;
  } else if (verdict.kind == SeqVerdict::kFill) {
    const auto it = FindRange(s.missing, seq);
    if (it != s.missing.end()) {
      --s.missing_count;
      if (it->second - it->first == 1) {
        s.missing.erase(it);
      } else if (it->first == seq) {
        ++it->first;
      } else if (it->second == seq + 1) {
        --it->second;
      } else {  // split [first, end) into [first, seq) and [seq + 1, end)
        const std::uint64_t end = it->second;
        it->second = seq;
        s.missing.insert(it + 1, {seq + 1, end});
      }
    }
  }
  s.rows += rows;
  if (lsn > 0) s.pending.emplace_back(lsn, seq);
}

void SequenceStreams::Forget(Stream& s) {
  // The oldest missing seqs go first: they are the least likely to be re-sent still.
  while (s.missing_count > kMaxMissing) {
    auto& front = s.missing.front();
    const std::uint64_t n = std::min(front.second - front.first, s.missing_count - kMaxMissing);
    front.first += n;
    s.missing_count -= n;
    forgotten_ += n;
    if (front.first == front.second) s.missing.erase(s.missing.begin());
  }
}

void SequenceStreams::MarkDurable(std::uint64_t lsn) {
  for (auto& [key, s] : streams_) {
    auto covered = s.pending.begin();
    while (covered != s.pending.end() && covered->first <= lsn) ++covered;
    s.pending.erase(s.pending.begin(), covered);
  }
}

void SequenceStreams::MarkAllDurable() {
  for (auto& [key, s] : streams_) s.pending.clear();
}

std::uint64_t SequenceStreams::missing() const {
  std::uint64_t n = 0;
  for (const auto& [key, s] : streams_) n += s.missing_count;
  return n;
}

void SequenceStreams::FillAck(bool log, std::vector<transport::AckEntry>& entries) const {
  entries.resize(streams_.size());
  std::size_t i = 0;
  for (const auto& [key, s] : streams_) {
    transport::AckEntry& e = entries[i++];
    e.actor_id = key.actor_id;
    e.incarnation = key.incarnation;
    e.ingested_seq = static_cast<std::int64_t>(s.next_seq) - 1;
    // Every seq below the first missing one is held.
    std::int64_t durable =
        static_cast<std::int64_t>(s.missing.empty() ? s.next_seq : s.missing.front().first) - 1;
    if (log) {
      for (const auto& [lsn, seq] : s.pending) {
        durable = std::min(durable, static_cast<std::int64_t>(seq) - 1);
      }
    }
    e.durable_seq = durable;
  }
}

void SequenceStreams::ToProto(SequenceState& out) const {
  out.clear_streams();
  for (const auto& [key, s] : streams_) {
    StreamState* p = out.add_streams();
    p->set_actor_id(key.actor_id);
    p->set_incarnation(key.incarnation);
    p->set_next_seq(s.next_seq);
    p->set_rows(s.rows);
    for (const auto& [first, end] : s.missing) {
      MissingRange* r = p->add_missing();
      r->set_first(first);
      r->set_end(end);
    }
  }
}

Status SequenceStreams::FromProto(const SequenceState& in) {
  std::map<StreamKey, Stream> streams;
  std::map<std::uint32_t, std::uint32_t> newest;
  for (const StreamState& p : in.streams()) {
    const StreamKey key{p.actor_id(), p.incarnation()};
    Stream s;
    s.next_seq = p.next_seq();
    s.rows = p.rows();
    std::uint64_t floor = 0;
    for (const MissingRange& r : p.missing()) {
      if (r.first() < floor || r.first() >= r.end() || r.end() > s.next_seq) {
        return Status::Error("snapshot sequence state of " + Name(key.actor_id, key.incarnation) +
                             ": missing range [" + std::to_string(r.first()) + ", " +
                             std::to_string(r.end()) + ") is not ascending below next_seq " +
                             std::to_string(s.next_seq) +
                             " (corrupt snapshot; restore another one)");
      }
      s.missing.emplace_back(r.first(), r.end());
      s.missing_count += r.end() - r.first();
      floor = r.end();
    }
    if (!streams.emplace(key, std::move(s)).second) {
      return Status::Error("snapshot sequence state lists " + Name(key.actor_id, key.incarnation) +
                           " twice (corrupt snapshot; restore another one)");
    }
    std::uint32_t& n = newest[key.actor_id];
    n = std::max(n, key.incarnation);
  }
  streams_ = std::move(streams);
  newest_ = std::move(newest);
  return Status::Ok();
}

}  // namespace dfc::replay
