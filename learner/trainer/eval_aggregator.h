// EvalAggregator: the learner role's evaluation bookkeeping. The learner asks every live actor
// for a share of an evaluation's episodes; their results arrive over the bus in any order, and
// some never arrive (an actor restarted, stopped or failed). This class combines the answers of
// each request into one evaluation, and decides when a request is done:
//
//   - complete: every actor asked has answered, or is known never to answer — its status says
//     stopped / failed, or shows a new incarnation (a restarted actor never sees old requests),
//     so a dead actor does not hold the run's end for the whole timeout;
//   - timed out: `timeout_s` after it was asked, with whatever arrived by then.
//
// Done requests come out of TakeDone in request (step) order, stopping at the first one still
// waiting: a later evaluation that completes first is held back, so eval.csv's steps stay in
// order. A done request with no episodes at all (no actor answered) is dropped.
//
// Time is passed in, so the rules are unit-tested without sleeping. Thread-safety: none.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <vector>

#include "common/transport/messages.h"

namespace dfc::learner {

// One evaluation, combined over the actors that answered.
struct EvalSummaryRow {
  std::int64_t step = 0;
  std::int64_t policy_version = 0;
  int actors = 0;  // results received
  int episodes = 0;
  double success = 0;      // percent of the episodes
  double success_std = 0;  // percent: sqrt(p (1 - p)) of one episode's success
  double return_mean = 0;
  double return_std = 0;
  double length_mean = 0;
};

class EvalAggregator {
 public:
  using Clock = std::chrono::steady_clock;
  explicit EvalAggregator(double timeout_s) : timeout_s_(timeout_s) {}

  // A request sent at `now` to the actors `awaiting` (actor id -> incarnation).
  void Ask(std::uint64_t request_id, std::int64_t step, std::int64_t policy_version,
           std::map<std::uint32_t, std::uint32_t> awaiting, Clock::time_point now);
  // One actor's answer; answers to unknown (already done) requests are ignored.
  void Add(const transport::EvalResult& result);
  // An actor's status: `gone` (stopped / failed) or a new incarnation releases what it owed.
  void ActorStatus(std::uint32_t actor_id, std::uint32_t incarnation, bool gone);

  // The requests done at `now`, in request order (see above), removed from the pending set.
  std::vector<EvalSummaryRow> TakeDone(Clock::time_point now);

  bool empty() const { return pending_.empty(); }
  std::size_t pending() const { return pending_.size(); }

 private:
  struct Pending {
    std::int64_t step = 0;
    std::int64_t policy_version = 0;
    Clock::time_point asked;
    std::map<std::uint32_t, std::uint32_t> awaiting;
    int reported = 0;
    int episodes = 0, successes = 0;
    double return_sum = 0, return_sq_sum = 0, length_sum = 0;
  };
  double timeout_s_;
  std::map<std::uint64_t, Pending> pending_;
};

}  // namespace dfc::learner
