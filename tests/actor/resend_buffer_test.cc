// ResendBuffer: keeps batches in seq order across the ring's wrap, drops through a durable seq,
// counts the rows above a seq, refuses past its capacity, and recycles its slots without
// allocating once warm.
#include "actor/resend_buffer.h"

#include <gtest/gtest.h>

#include "tests/support/alloc_counter.h"

namespace dfc::actor {
namespace {

transport::TransitionBatch Batch(std::uint64_t seq, int rows) {
  transport::TransitionBatch b;
  b.obs_dim = 2;
  b.action_dim = 2;
  b.seq = seq;
  for (int r = 0; r < rows; ++r) {
    const float obs[2] = {static_cast<float>(seq), static_cast<float>(r)};
    const float act[2] = {0.5f, -0.5f};
    b.Append({.observations = obs,
              .actions = act,
              .rewards = 1.0f,
              .next_observations = obs,
              .masks = 1.0f,
              .terminals = 0.0f});
  }
  return b;
}

TEST(ResendBufferTest, KeepsInSeqOrderAcrossTheWrapAndDropsThroughTheDurableSeq) {
  ResendBuffer buf(3);
  const auto now = ResendBuffer::Clock::now();
  for (std::uint64_t s = 0; s < 3; ++s) buf.Keep(Batch(s, static_cast<int>(s) + 1), now);
  EXPECT_TRUE(buf.full());
  EXPECT_EQ(buf.RowsAbove(-1), 1 + 2 + 3);
  EXPECT_EQ(buf.RowsAbove(0), 2 + 3);
  EXPECT_EQ(buf.DropThrough(-1), 0);  // nothing durable yet
  EXPECT_EQ(buf.DropThrough(1), 2);
  EXPECT_EQ(buf.size(), 1);
  buf.Keep(Batch(3, 4), now);
  buf.Keep(Batch(4, 5), now);  // wraps round the ring
  ASSERT_EQ(buf.size(), 3);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(buf.at(i).batch.seq, static_cast<std::uint64_t>(2 + i));
    EXPECT_EQ(buf.at(i).batch.observations[0], static_cast<float>(2 + i));  // its own copy
  }
  EXPECT_EQ(buf.RowsAbove(3), 5);
  EXPECT_EQ(buf.DropThrough(10), 3);
  EXPECT_TRUE(buf.empty());
}

TEST(ResendBufferTest, ARecycledSlotAllocatesNothing) {
  ResendBuffer buf(4);
  const auto now = ResendBuffer::Clock::now();
  const transport::TransitionBatch full = Batch(0, 8);
  transport::TransitionBatch b = full;
  std::uint64_t seq = 0;
  for (; seq < 4; ++seq) {  // warm: every slot once holds a full batch
    b.seq = seq;
    buf.Keep(b, now);
  }
  buf.DropThrough(static_cast<std::int64_t>(seq));
  testing::ScopedAllocCounter counter;
  for (int round = 0; round < 20; ++round, ++seq) {
    b.seq = seq;
    buf.Keep(b, now);
    if (buf.full()) buf.DropThrough(static_cast<std::int64_t>(seq) - 1);
  }
  EXPECT_EQ(counter.count(), 0);
}

}  // namespace
}  // namespace dfc::actor
