// ResendBuffer: the transition batches an actor has sent whose seq its replay has not yet
// acknowledged as durable (transport::ReplayAck), oldest first (docs/running.md, "Nothing lost on
// kill -9"). The actor re-sends them when the replay restarts (a new ack epoch) and when one stays
// un-acked while later ones are acked (lost in flight); it drops them as the acks advance.
//
// Owns a ring of `capacity` slots, each a TransitionBatch whose columns keep their capacity when
// the slot is recycled: once every slot has held a full batch, Keep allocates nothing. The batches
// arrive in seq order (one actor stream), so the ring is sorted by seq. A full buffer refuses
// more: the actor stops collecting ("backlog") rather than drop a batch.
//
// Thread-safety: none; the actor's one thread.
#pragma once

#include <chrono>
#include <cstdint>
#include <vector>

#include "common/transport/messages.h"

namespace dfc::actor {

class ResendBuffer {
 public:
  using Clock = std::chrono::steady_clock;
  struct Entry {
    transport::TransitionBatch batch;
    Clock::time_point last_sent;  // the last Write, ok or not
    bool due = false;             // to be written again: a new ack epoch, or a failed Write
  };

  explicit ResendBuffer(int capacity);

  int capacity() const { return static_cast<int>(slots_.size()); }
  int size() const { return size_; }
  bool full() const { return size_ == capacity(); }
  bool empty() const { return size_ == 0; }

  // Copies `batch` (its seq above every kept one) into the next slot. Requires !full().
  Entry& Keep(const transport::TransitionBatch& batch, Clock::time_point sent);
  // Drops the oldest batches while their seq <= durable_seq (-1: none is durable); how many.
  int DropThrough(std::int64_t durable_seq);
  // The i-th oldest kept batch, 0 <= i < size().
  Entry& at(int i) { return slots_[(head_ + i) % slots_.size()]; }
  const Entry& at(int i) const { return slots_[(head_ + i) % slots_.size()]; }
  // The rows of the kept batches whose seq > seq (-1: all of them).
  std::int64_t RowsAbove(std::int64_t seq) const;

 private:
  std::vector<Entry> slots_;
  std::size_t head_ = 0;  // the oldest
  int size_ = 0;
};

}  // namespace dfc::actor
