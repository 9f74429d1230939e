#include "learner/trainer/credited_batch_source.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <utility>

#include "common/clock.h"

namespace dfc::learner {
namespace {

using Clock = std::chrono::steady_clock;

constexpr double kCreditRefreshS = 2.0;  // re-ask for credits a restarted replay forgot
constexpr double kWaitingAfterS = 0.5;   // then the state says "waiting"

}  // namespace

CreditedBatchSource::CreditedBatchSource(CreditedBatchSourceOptions options)
    : options_(std::move(options)) {}

StatusOr<std::unique_ptr<CreditedBatchSource>> CreditedBatchSource::Make(
    CreditedBatchSourceOptions options, transport::Bus& bus) {
  if (options.prefetch < 1 || options.prefetch > 8) {
    return Status::Error("learner: prefetch must be 1..8 (the sample-batch topic keeps 8)");
  }
  if (options.batch_size <= 0 || options.obs_dim <= 0 || options.action_dim <= 0) {
    return Status::Error("learner: batch size and dims must be positive");
  }
  std::unique_ptr<CreditedBatchSource> s(new CreditedBatchSource(std::move(options)));
  DFC_ASSIGN_OR_RETURN(auto requests, bus.MakePublisher<transport::SampleRequest>());
  s->requests_ = std::move(requests);
  DFC_ASSIGN_OR_RETURN(auto batches, bus.MakeSubscriber<transport::SampleBatch>());
  s->batches_ = std::move(batches);
  return s;
}

Status CreditedBatchSource::RequestCredits() {
  if (outstanding_ >= options_.prefetch) return Status::Ok();
  transport::SampleRequest r;
  r.learner_id = options_.learner_id;
  r.request_seq = ++request_seq_;
  r.credits = options_.prefetch - outstanding_;
  r.batch_size = options_.batch_size;
  r.online = options_.online && options_.online();
  DFC_RETURN_IF_ERROR(requests_->Write(r));
  outstanding_ = options_.prefetch;
  return Status::Ok();
}

StatusOr<bool> CreditedBatchSource::Next(Batch& batch) {
  DFC_RETURN_IF_ERROR(RequestCredits());
  const int want = options_.batch_size;
  const auto waiting_since = Clock::now();
  auto last_refresh = waiting_since;
  for (;;) {
    inbox_.clear();
    batches_->Take(inbox_, 1);
    if (!inbox_.empty()) {
      transport::SampleBatch& b = inbox_.front();
      outstanding_ = std::max(0, outstanding_ - 1);
      if (Status s = transport::Validate(b, options_.obs_dim, options_.action_dim, want); !s.ok()) {
        ++rejected_;
        last_rejection_ = s.message();
        DFC_RETURN_IF_ERROR(RequestCredits());
        continue;
      }
      if (b.seq > next_seq_) skipped_ += static_cast<std::int64_t>(b.seq - next_seq_);
      next_seq_ = b.seq + 1;
      // Validate checked every column's size: rows x its width.
#define DFC_COPY_COLUMN(name, width) \
  std::memcpy(batch.name.data(), b.name.data(), sizeof(float) * b.name.size());
      DFC_SAMPLE_COLUMNS(DFC_COPY_COLUMN)
#undef DFC_COPY_COLUMN
      wait_s_ += SecondsSince(waiting_since);
      state_ = "running";
      return true;
    }
    if (options_.stopped && options_.stopped()) return false;
    batches_->Wait(std::chrono::milliseconds(20));
    if (SecondsSince(waiting_since) > kWaitingAfterS)
      state_ = "waiting";  // on the replay or its limiter
    if (SecondsSince(last_refresh) > kCreditRefreshS) {
      // A replay that restarted has forgotten our credits: ask again (it caps them).
      outstanding_ = 0;
      DFC_RETURN_IF_ERROR(RequestCredits());
      last_refresh = Clock::now();
    }
    if (options_.while_waiting) DFC_RETURN_IF_ERROR(options_.while_waiting());
  }
}

}  // namespace dfc::learner
