#include "replay/rate_limiter.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace dfc::replay {

RateLimiterOptions RateLimiterOptions::MinSize(std::int64_t min_size) {
  RateLimiterOptions o;
  o.samples_per_insert = 1.0;
  o.min_size_to_sample = min_size;
  return o;
}

StatusOr<RateLimiterOptions> RateLimiterOptions::SampleToInsertRatio(double samples_per_insert,
                                                                     std::int64_t min_size,
                                                                     double error_buffer) {
  RateLimiterOptions o;
  o.samples_per_insert = samples_per_insert;
  o.min_size_to_sample = min_size;
  const double offset = static_cast<double>(min_size) * samples_per_insert;
  o.min_diff = offset - error_buffer;
  o.max_diff = offset + error_buffer;
  DFC_RETURN_IF_ERROR(o.Validate());
  return o;
}

Status RateLimiterOptions::Validate() const {
  std::ostringstream msg;
  if (!(samples_per_insert > 0) || !std::isfinite(samples_per_insert)) {
    msg << "rate limiter: samples_per_insert must be a positive number, got " << samples_per_insert;
  } else if (min_size_to_sample < 1) {
    msg << "rate limiter: min_size_to_sample must be >= 1, got " << min_size_to_sample;
  } else if (!(max_diff - min_diff >= 2.0 * std::max(1.0, samples_per_insert))) {
    msg << "rate limiter: the allowed range [min_diff, max_diff] = [" << min_diff << ", "
        << max_diff << "] is narrower than 2 * max(1, samples_per_insert) = "
        << 2.0 * std::max(1.0, samples_per_insert)
        << ", so inserts and samples could both be blocked; raise the error buffer";
  } else if (min_diff > static_cast<double>(min_size_to_sample) * samples_per_insert) {
    msg << "rate limiter: min_diff " << min_diff << " > min_size_to_sample * samples_per_insert = "
        << static_cast<double>(min_size_to_sample) * samples_per_insert
        << ": sampling could never start (certain deadlock); lower min_diff or raise min_size";
  } else {
    return Status::Ok();
  }
  return Status::Error(msg.str());
}

std::string RateLimiterOptions::DebugString() const {
  std::ostringstream out;
  out << "spi=" << samples_per_insert << " min_size=" << min_size_to_sample << " diff=[" << min_diff
      << ", " << max_diff << "]";
  return out.str();
}

RateLimiter::RateLimiter(RateLimiterOptions options) : options_(options) {
  const Status s = options_.Validate();
  DFC_CHECK(s.ok()) << s.message();
}

double RateLimiter::cursor() const {
  return static_cast<double>(state_.inserts) * options_.samples_per_insert -
         static_cast<double>(state_.samples);
}

bool RateLimiter::CanSample(std::int64_t n) const {
  return items() >= options_.min_size_to_sample &&
         cursor() - static_cast<double>(n) >= options_.min_diff;
}

bool RateLimiter::CanInsert(std::int64_t n) const {
  return state_.inserts + n - state_.deletes <= options_.min_size_to_sample ||
         cursor() + static_cast<double>(n) * options_.samples_per_insert <= options_.max_diff;
}

double RateLimiterCallStats::BlockedPerCallS() const {
  const std::int64_t calls = completed + (pending ? 1 : 0);
  return calls > 0 ? (completed_wait_s + pending_wait_s) / static_cast<double>(calls) : 0.0;
}

void RateLimiter::Calls::Block(Clock::time_point now) {
  if (pending) return;
  pending = true;
  pending_since = now;
}

void RateLimiter::Calls::Complete(Clock::time_point now, bool ends_wait) {
  ++completed;
  if (!pending || !ends_wait) return;
  ++limited;
  completed_wait += std::max(Clock::duration::zero(), now - pending_since);
  pending = false;
}

RateLimiterCallStats RateLimiter::Calls::Stats(Clock::time_point now) const {
  using Seconds = std::chrono::duration<double>;
  RateLimiterCallStats s;
  s.completed = completed;
  s.limited = limited;
  s.completed_wait_s = Seconds(completed_wait).count();
  s.pending = pending;
  if (pending) s.pending_wait_s = std::max(0.0, Seconds(now - pending_since).count());
  return s;
}

void RateLimiter::Sample(std::int64_t n, Clock::time_point now) {
  state_.samples += n;
  samples_.Complete(now, /*ends_wait=*/true);
}

void RateLimiter::Insert(std::int64_t n, Clock::time_point now) {
  const bool within_limit = CanInsert(n);
  state_.inserts += n;
  inserts_.Complete(now, /*ends_wait=*/within_limit);
}

void RateLimiter::SampleBlocked(Clock::time_point now) { samples_.Block(now); }
void RateLimiter::InsertBlocked(Clock::time_point now) { inserts_.Block(now); }

RateLimiterInfo RateLimiter::Info(Clock::time_point now) const {
  return RateLimiterInfo{.options = options_,
                         .cursor = cursor(),
                         .insert_stats = inserts_.Stats(now),
                         .sample_stats = samples_.Stats(now)};
}

void RateLimiter::Restore(const State& saved, std::int64_t received, RestoreMode mode) {
  inserts_ = Calls{};
  samples_ = Calls{};
  if (mode == RestoreMode::kExact) {
    state_ = saved;
    return;
  }
  state_.inserts = received;
  state_.deletes = 0;
  double target = 0.0;
  if (std::isfinite(options_.min_diff) && std::isfinite(options_.max_diff)) {
    target = 0.5 * (options_.min_diff + options_.max_diff);
  } else if (std::isfinite(options_.min_diff)) {
    target = options_.min_diff;
  } else if (std::isfinite(options_.max_diff)) {
    target = options_.max_diff;
  }
  // samples = inserts * spi - target, rounded down so the cursor lands at or just above target;
  // a table smaller than that (still warming up) restarts with no samples counted.
  state_.samples = std::max<std::int64_t>(
      0, static_cast<std::int64_t>(
             std::floor(static_cast<double>(received) * options_.samples_per_insert - target)));
}

}  // namespace dfc::replay
