// SequenceStreams (replay/sequence_streams.h): missing seqs accepted once, repeats refused, old
// incarnations stale but kept, the missing set bounded, durable_seq held back by the first
// missing and the first pending seq, and the snapshot form round-tripping.
#include "replay/sequence_streams.h"

#include <gtest/gtest.h>

#include <vector>

namespace dfc::replay {
namespace {

// Offers (actor, incarnation, seq) and accepts it unless it is a duplicate or stale; returns
// the verdict.
SeqVerdict::Kind Offer(SequenceStreams& s, std::uint32_t actor, std::uint32_t inc,
                       std::uint64_t seq, std::uint64_t lsn = 0) {
  const SeqVerdict v = s.Check(actor, inc, seq);
  if (v.kind == SeqVerdict::kNext || v.kind == SeqVerdict::kFill) {
    s.Accept(v, actor, inc, seq, /*rows=*/2, lsn);
  }
  return v.kind;
}

transport::AckEntry Ack(const SequenceStreams& s, bool log, std::uint32_t actor,
                        std::uint32_t inc) {
  std::vector<transport::AckEntry> entries;
  s.FillAck(log, entries);
  for (const auto& e : entries) {
    if (e.actor_id == actor && e.incarnation == inc) return e;
  }
  ADD_FAILURE() << "no ack entry for actor " << actor << " incarnation " << inc;
  return {};
}

TEST(SequenceStreamsTest, AGapFilledLaterIsAcceptedOnceAndARepeatIsADuplicate) {
  SequenceStreams s;
  EXPECT_EQ(Offer(s, 1, 0, 0), SeqVerdict::kNext);
  EXPECT_EQ(Offer(s, 1, 0, 4), SeqVerdict::kNext);  // 1, 2, 3 missing
  EXPECT_EQ(s.missing(), 3u);
  EXPECT_EQ(Offer(s, 1, 0, 2), SeqVerdict::kFill);  // a re-send, older after newer
  EXPECT_EQ(Offer(s, 1, 0, 2), SeqVerdict::kDuplicate);
  EXPECT_EQ(Offer(s, 1, 0, 4), SeqVerdict::kDuplicate);
  EXPECT_EQ(Offer(s, 1, 0, 0), SeqVerdict::kDuplicate);
  EXPECT_EQ(s.missing(), 2u);
  EXPECT_EQ(Offer(s, 1, 0, 1), SeqVerdict::kFill);
  EXPECT_EQ(Offer(s, 1, 0, 3), SeqVerdict::kFill);
  EXPECT_EQ(s.missing(), 0u);
  EXPECT_EQ(Offer(s, 1, 0, 3), SeqVerdict::kDuplicate);
  const auto& stream = s.streams().at({1, 0});
  EXPECT_EQ(stream.next_seq, 5u);
  EXPECT_EQ(stream.rows, 5 * 2);
  EXPECT_TRUE(stream.missing.empty());
}

TEST(SequenceStreamsTest, ANewIncarnationStartsAtZeroAndTheOldOneIsStaleButKept) {
  SequenceStreams s;
  // First sight of an actor: its first batch is the baseline, nothing below it is missing.
  EXPECT_EQ(Offer(s, 7, 0, 10), SeqVerdict::kNext);
  EXPECT_EQ(s.missing(), 0u);
  const SeqVerdict restart = s.Check(7, 1, 2);
  EXPECT_EQ(restart.kind, SeqVerdict::kNext);
  EXPECT_TRUE(restart.new_incarnation);
  EXPECT_EQ(restart.skipped, 2u);  // its seqs 0 and 1 have not come yet
  s.Accept(restart, 7, 1, 2, 1, 0);
  EXPECT_EQ(Offer(s, 7, 1, 0), SeqVerdict::kFill);
  const SeqVerdict late = s.Check(7, 0, 11);
  EXPECT_EQ(late.kind, SeqVerdict::kStale);
  EXPECT_EQ(late.newest_incarnation, 1u);
  ASSERT_EQ(s.streams().size(), 2u);  // both keys are still listed
  EXPECT_EQ(s.streams().at({7, 0}).next_seq, 11u);
}

TEST(SequenceStreamsTest, TheMissingSetKeepsTheNewestSeqsAndCountsTheForgotten) {
  SequenceStreams s;
  Offer(s, 1, 0, 0);
  Offer(s, 1, 0, SequenceStreams::kMaxMissing + 101);  // 1 .. kMaxMissing + 100 missing
  EXPECT_EQ(s.missing(), SequenceStreams::kMaxMissing);
  EXPECT_EQ(s.forgotten(), 100u);
  EXPECT_EQ(Offer(s, 1, 0, 100), SeqVerdict::kDuplicate);  // forgotten: never accepted again
  EXPECT_EQ(Offer(s, 1, 0, 101), SeqVerdict::kFill);
}

TEST(SequenceStreamsTest, DurableSeqStopsBelowTheFirstMissingAndTheFirstPendingSeq) {
  SequenceStreams s;
  for (std::uint64_t seq = 0; seq < 3; ++seq) Offer(s, 1, 0, seq, /*lsn=*/seq + 1);
  EXPECT_EQ(Ack(s, true, 1, 0).durable_seq, -1);  // nothing fsynced yet
  EXPECT_EQ(Ack(s, true, 1, 0).ingested_seq, 2);
  EXPECT_EQ(Ack(s, false, 1, 0).durable_seq, 2);  // no log: the ingested watermark
  s.MarkDurable(2);
  EXPECT_EQ(Ack(s, true, 1, 0).durable_seq, 1);
  Offer(s, 1, 0, 6, 4);  // 3, 4, 5 missing
  s.MarkDurable(4);
  EXPECT_EQ(Ack(s, true, 1, 0).durable_seq, 2);
  EXPECT_EQ(Ack(s, true, 1, 0).ingested_seq, 6);
  Offer(s, 1, 0, 3, 5);
  EXPECT_EQ(Ack(s, true, 1, 0).durable_seq, 2);  // 3 is held but not durable
  s.MarkDurable(5);
  EXPECT_EQ(Ack(s, true, 1, 0).durable_seq, 3);
  Offer(s, 1, 0, 4, 6);
  Offer(s, 1, 0, 5, 7);
  s.MarkAllDurable();  // a snapshot covers everything
  EXPECT_EQ(Ack(s, true, 1, 0).durable_seq, 6);
}

TEST(SequenceStreamsTest, TheSnapshotFormRoundTripsAndRefusesBadRanges) {
  SequenceStreams s;
  Offer(s, 1, 0, 0);
  Offer(s, 1, 0, 9);  // 1 .. 8 missing
  Offer(s, 1, 0, 4);  // splits it
  Offer(s, 2, 3, 5);
  SequenceState proto;
  s.ToProto(proto);
  SequenceStreams back;
  ASSERT_TRUE(back.FromProto(proto).ok());
  EXPECT_EQ(back.missing(), 7u);
  EXPECT_EQ(back.streams().at({1, 0}).missing, s.streams().at({1, 0}).missing);
  EXPECT_EQ(back.streams().at({1, 0}).rows, 3 * 2);
  EXPECT_EQ(Offer(back, 1, 0, 4), SeqVerdict::kDuplicate);
  EXPECT_EQ(Offer(back, 1, 0, 5), SeqVerdict::kFill);
  EXPECT_EQ(Offer(back, 2, 2, 9), SeqVerdict::kStale);
  proto.mutable_streams(0)->mutable_missing(0)->set_end(100);  // past next_seq 10
  const Status bad = back.FromProto(proto);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("actor 1 incarnation 0"), std::string::npos) << bad.message();
}

}  // namespace
}  // namespace dfc::replay
