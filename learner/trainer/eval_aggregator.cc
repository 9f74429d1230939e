#include "learner/trainer/eval_aggregator.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace dfc::learner {

void EvalAggregator::Ask(std::uint64_t request_id, std::int64_t step, std::int64_t policy_version,
                         std::map<std::uint32_t, std::uint32_t> awaiting, Clock::time_point now) {
  Pending& p = pending_[request_id];
  p.step = step;
  p.policy_version = policy_version;
  p.asked = now;
  p.awaiting = std::move(awaiting);
}

void EvalAggregator::Add(const transport::EvalResult& r) {
  auto it = pending_.find(r.request_id);
  if (it == pending_.end()) return;
  Pending& p = it->second;
  ++p.reported;
  p.awaiting.erase(r.actor_id);
  p.episodes += r.episodes;
  p.successes += r.successes;
  p.return_sum += r.return_sum;
  p.return_sq_sum += r.return_sq_sum;
  p.length_sum += r.length_sum;
}

void EvalAggregator::ActorStatus(std::uint32_t actor_id, std::uint32_t incarnation, bool gone) {
  for (auto& [request, p] : pending_) {
    auto it = p.awaiting.find(actor_id);
    if (it != p.awaiting.end() && (gone || it->second != incarnation)) p.awaiting.erase(it);
  }
}

std::vector<EvalSummaryRow> EvalAggregator::TakeDone(Clock::time_point now) {
  std::vector<EvalSummaryRow> done;
  for (auto it = pending_.begin(); it != pending_.end();) {
    const Pending& p = it->second;
    const double waited = std::chrono::duration<double>(now - p.asked).count();
    if (!p.awaiting.empty() && waited < timeout_s_) break;
    if (p.episodes > 0) {
      const double n = p.episodes;
      const double rate = p.successes / n;
      const double mean = p.return_sum / n;
      const double var = std::max(0.0, p.return_sq_sum / n - mean * mean);
      done.push_back({.step = p.step,
                      .policy_version = p.policy_version,
                      .actors = p.reported,
                      .episodes = p.episodes,
                      .success = 100.0 * rate,
                      .success_std = 100.0 * std::sqrt(rate * (1 - rate)),
                      .return_mean = mean,
                      .return_std = std::sqrt(var),
                      .length_mean = p.length_sum / n});
    }
    it = pending_.erase(it);
  }
  return done;
}

}  // namespace dfc::learner
