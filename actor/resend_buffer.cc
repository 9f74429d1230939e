#include "actor/resend_buffer.h"

#include "common/check.h"

namespace dfc::actor {

ResendBuffer::ResendBuffer(int capacity) : slots_(static_cast<std::size_t>(capacity)) {
  DFC_CHECK(capacity > 0);
}

ResendBuffer::Entry& ResendBuffer::Keep(const transport::TransitionBatch& batch,
                                        Clock::time_point sent) {
  DFC_CHECK(!full());
  DFC_CHECK(empty() || batch.seq > at(size_ - 1).batch.seq);
  Entry& e = slots_[(head_ + static_cast<std::size_t>(size_)) % slots_.size()];
  // Copy-assignment reuses each column's capacity: a recycled slot allocates nothing.
  e.batch = batch;
  e.last_sent = sent;
  e.due = false;
  ++size_;
  return e;
}

int ResendBuffer::DropThrough(std::int64_t durable_seq) {
  int dropped = 0;
  while (size_ > 0 && static_cast<std::int64_t>(at(0).batch.seq) <= durable_seq) {
    head_ = (head_ + 1) % slots_.size();
    --size_;
    ++dropped;
  }
  return dropped;
}

std::int64_t ResendBuffer::RowsAbove(std::int64_t seq) const {
  std::int64_t rows = 0;
  for (int i = size_ - 1; i >= 0 && static_cast<std::int64_t>(at(i).batch.seq) > seq; --i) {
    rows += at(i).batch.rows;
  }
  return rows;
}

}  // namespace dfc::actor
