#include "replay/replay_process.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "common/transport/topic_traits.h"
#include "replay/snapshot.h"

namespace dfc::replay {
namespace {

constexpr int kMaxTakePerPoll = 64;
constexpr int kMaxActorRowsInStatus = 32;
// While online, a status with a fresh insert budget at most this often after traffic.
constexpr double kBudgetStatusEveryS = 0.005;
// Outstanding credits never exceed the sample-batch topic's history: more batches in flight than
// the learner's reader keeps would overwrite ones it has not taken yet.
constexpr int kMaxCredits = transport::TopicTraits<transport::SampleBatch>::kDepth;

double SecondsBetween(std::chrono::steady_clock::time_point a,
                      std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

}  // namespace

StatusOr<std::unique_ptr<ReplayProcess>> ReplayProcess::Make(ReplayProcessOptions options,
                                                             transport::Bus& bus) {
  if (options.obs_dim <= 0 || options.action_dim <= 0 || options.capacity <= 0) {
    return Status::Error("replay server: obs_dim, action_dim and capacity must be positive");
  }
  DFC_ASSIGN_OR_RETURN(auto limiter,
                       RateLimiterOptions::SampleToInsertRatio(
                           options.samples_per_insert, options.min_size, options.error_buffer));
  std::unique_ptr<ReplayProcess> s(new ReplayProcess(std::move(options), limiter, bus));
  DFC_ASSIGN_OR_RETURN(s->transitions_, bus.MakeSubscriber<transport::TransitionBatch>());
  DFC_ASSIGN_OR_RETURN(s->requests_, bus.MakeSubscriber<transport::SampleRequest>());
  DFC_ASSIGN_OR_RETURN(s->batches_, bus.MakePublisher<transport::SampleBatch>());
  DFC_ASSIGN_OR_RETURN(s->status_, bus.MakePublisher<transport::ProcessStatus>());
  s->PublishStatus("starting");
  return s;
}

ReplayProcess::ReplayProcess(ReplayProcessOptions options, RateLimiterOptions limiter,
                             transport::Bus& /*bus*/)
    : options_(std::move(options)),
      table_(std::make_unique<ReplayTable>(TableSpec{.obs_dim = options_.obs_dim,
                                                     .action_dim = options_.action_dim,
                                                     .capacity = options_.capacity})),
      limiter_(limiter),
      rng_(options_.seed ^ 0xA5A5A5A5ull),
      start_(std::chrono::steady_clock::now()),
      last_status_(start_),
      last_snapshot_(start_) {
  inbox_.reserve(kMaxTakePerPoll);
}

Status ReplayProcess::LoadOffline(const Dataset& dataset) { return table_->LoadOffline(dataset); }

StatusOr<bool> ReplayProcess::Restore() {
  if (options_.snapshot_path.empty() || !std::filesystem::exists(options_.snapshot_path)) {
    return false;
  }
  RateLimiter::State state;
  DFC_RETURN_IF_ERROR(ReadTableSnapshot(options_.snapshot_path, *table_, &state));
  // The limiter counts online transitions; recentre its cursor so a restored replay serves at
  // once (replay/rate_limiter.h's restore rule) instead of waiting for new inserts forever.
  limiter_.Restore(state, table_->total_appended(), RestoreMode::kRecentre);
  online_ = state.inserts > 0;
  return true;
}

Status ReplayProcess::Snapshot() {
  if (options_.snapshot_path.empty()) return Status::Ok();
  DFC_RETURN_IF_ERROR(WriteTableSnapshot(*table_, options_.snapshot_path, &limiter_, "online"));
  ++counters_.snapshots;
  last_snapshot_ = std::chrono::steady_clock::now();
  return Status::Ok();
}

void ReplayProcess::Ingest(const transport::TransitionBatch& b) {
  ++counters_.batches_received;
  if (Status s = transport::Validate(b, options_.obs_dim, options_.action_dim); !s.ok()) {
    ++counters_.rejected;
    counters_.last_error = s.message();
    return;
  }
  auto found = actors_.find(b.actor_id);
  if (found == actors_.end()) {
    // First batch this server sees from the actor (a new actor, or this server restarted from a
    // snapshot, which keeps no streams): it sets the baseline, nothing before it is a gap.
    found = actors_.emplace(b.actor_id, ActorStream{b.incarnation, b.seq, 0, {}}).first;
  }
  ActorStream& stream = found->second;
  if (b.incarnation != stream.incarnation) {
    if (b.incarnation < stream.incarnation) {  // a stale process from before a restart
      ++counters_.rejected;
      counters_.last_error = "transitions from actor " + std::to_string(b.actor_id) +
                             " incarnation " + std::to_string(b.incarnation) +
                             " after incarnation " + std::to_string(stream.incarnation);
      return;
    }
    if (stream.next_seq > 0 || stream.incarnation > 0) ++counters_.restarts;
    stream = ActorStream{b.incarnation, 0, 0, {}};
  }
  if (b.seq < stream.next_seq) {
    ++counters_.duplicates;
    return;
  }
  counters_.gaps += static_cast<std::int64_t>(b.seq - stream.next_seq);
  stream.next_seq = b.seq + 1;
  stream.policy_version = b.policy_version;
  stream.last_seen = std::chrono::steady_clock::now();
  // Row r of each transition column: its value (width one) or the address of its row.
  const ColumnDims dims{.obs = static_cast<std::size_t>(b.obs_dim),
                        .action = static_cast<std::size_t>(b.action_dim)};
  for (int r = 0; r < b.rows; ++r) {
    const auto at = static_cast<std::size_t>(r);
    replay::TransitionView row;
#define DFC_ROW_COLUMN(name, width) TakeRow(row.name, b.name.data(), at, dims.width);
    DFC_TRANSITION_COLUMNS(DFC_ROW_COLUMN)
#undef DFC_ROW_COLUMN
    table_->Append(row);
  }
  if (online_) {
    if (!limiter_.CanInsert(b.rows)) counters_.over_limit += b.rows;
    limiter_.Insert(b.rows, stream.last_seen);
  }
  counters_.transitions_inserted += b.rows;
}

void ReplayProcess::Serve() {
  if (table_->size() == 0) return;
  for (auto& [learner_id, c] : learners_) {
    while (c.credits > 0) {
      if (online_ && !limiter_.CanSample(c.batch_size)) {
        limiter_.SampleBlocked(std::chrono::steady_clock::now());  // the credit waits
        return;
      }
      if (batch_rows_ != c.batch_size) {
        batch_ = table_->MakeBatch(c.batch_size);
        batch_rows_ = c.batch_size;
      }
      table_->Sample(rng_, batch_);
      transport::SampleBatch& out = outgoing_;
      out.learner_id = learner_id;
      out.seq = c.next_seq++;
      out.obs_dim = options_.obs_dim;
      out.action_dim = options_.action_dim;
      out.rows = c.batch_size;
      // batch_ holds exactly batch_size rows of each column (MakeBatch).
#define DFC_COPY_COLUMN(name, width) \
  out.name.assign(batch_.name.data(), batch_.name.data() + batch_.name.size());
      DFC_SAMPLE_COLUMNS(DFC_COPY_COLUMN)
#undef DFC_COPY_COLUMN
      transport::Seal(out);
      if (Status s = batches_->Write(out); !s.ok()) {
        counters_.last_error = "sample batch: " + s.message();
        return;  // keep the credit; try again next round
      }
      if (online_) limiter_.Sample(c.batch_size, std::chrono::steady_clock::now());
      --c.credits;
      ++counters_.batches_served;
    }
  }
}

StatusOr<bool> ReplayProcess::Poll(std::chrono::milliseconds wait) {
  bool serving = false;
  for (const auto& [id, c] : learners_) serving = serving || c.credits > 0;
  const bool can_serve = serving && table_->size() > 0 &&
                         (!online_ || limiter_.CanSample(learners_.begin()->second.batch_size));
  if (!can_serve) {
    // Wait for transitions first (they unblock a limited learner), then for requests.
    const auto half = std::max(std::chrono::milliseconds(1), wait / 2);
    if (!transitions_->Wait(half)) requests_->Wait(half);
  }
  bool did = false;
  inbox_.clear();
  transitions_->Take(inbox_, kMaxTakePerPoll);
  for (const auto& b : inbox_) Ingest(b);
  did = did || !inbox_.empty();
  request_inbox_.clear();
  requests_->Take(request_inbox_, kMaxTakePerPoll);
  for (const transport::SampleRequest& r : request_inbox_) {
    ++counters_.requests;
    Credits& c = learners_[r.learner_id];
    if (r.batch_size <= 0 || r.credits < 0) {
      ++counters_.rejected;
      counters_.last_error = "sample request with batch size " + std::to_string(r.batch_size) +
                             " and credits " + std::to_string(r.credits);
      continue;
    }
    c.credits = std::min(kMaxCredits, c.credits + r.credits);
    c.batch_size = r.batch_size;
    if (r.online && !online_) online_ = true;  // the learner's online phase starts the limiter
  }
  did = did || !request_inbox_.empty();
  const std::int64_t served_before = counters_.batches_served;
  Serve();
  did = did || counters_.batches_served != served_before;

  const auto now = std::chrono::steady_clock::now();
  // Admission goes out soon after it changes (actors spend the insert budget of the last status
  // they saw), the rest periodically.
  const bool can_insert = !online_ || limiter_.CanInsert(1);
  if (!can_insert) limiter_.InsertBlocked(now);  // the actors pause until it admits again
  const double since = SecondsBetween(last_status_, now);
  if (can_insert != announced_can_insert_ || since >= options_.status_every_s ||
      (online_ && did && since >= kBudgetStatusEveryS)) {
    PublishStatus("running");
  }
  if (options_.snapshot_every_s > 0 &&
      SecondsBetween(last_snapshot_, now) >= options_.snapshot_every_s) {
    DFC_RETURN_IF_ERROR(Snapshot());
  }
  return did;
}

transport::ProcessStatus ReplayProcess::MakeStatus(const std::string& state) const {
  transport::ProcessStatus s;
  s.role = "replay";
  s.id = options_.id;
  s.host = options_.host;
  s.pid = options_.pid;
  s.state = state;
  s.steps = counters_.transitions_inserted;
  s.time_s = SecondsBetween(start_, std::chrono::steady_clock::now());
  const bool can_insert = !online_ || limiter_.CanInsert(1);
  // Transitions the limiter admits before refusing, shared by the actors that send them.
  double budget = 1e9;
  if (online_) {
    const RateLimiterOptions& lo = limiter_.options();
    budget = std::max(0.0, std::floor((lo.max_diff - limiter_.cursor()) / lo.samples_per_insert));
  }
  int active = 0;
  const auto now = std::chrono::steady_clock::now();
  for (const auto& [id, a] : actors_) active += SecondsBetween(a.last_seen, now) < 5.0;
  s.metrics = {{"size", static_cast<double>(table_->size())},
               {"offline_rows", static_cast<double>(table_->offline_rows())},
               {"online_rows", static_cast<double>(table_->total_appended())},
               {"inserts_per_s", insert_rate_},
               {"batches_served", static_cast<double>(counters_.batches_served)},
               {"requests", static_cast<double>(counters_.requests)},
               {"rejected", static_cast<double>(counters_.rejected)},
               {"duplicates", static_cast<double>(counters_.duplicates)},
               {"gaps", static_cast<double>(counters_.gaps)},
               {"restarts", static_cast<double>(counters_.restarts)},
               {"over_limit", static_cast<double>(counters_.over_limit)},
               {"snapshots", static_cast<double>(counters_.snapshots)},
               {"actors", static_cast<double>(active)},
               {"online", online_ ? 1.0 : 0.0},
               {"limiter_cursor", limiter_.cursor()},
               {"limiter_inserts", static_cast<double>(limiter_.state().inserts)},
               {"limiter_samples", static_cast<double>(limiter_.state().samples)},
               {"can_insert", can_insert ? 1.0 : 0.0},
               {"insert_budget", budget}};
  // The limiter's call statistics (Reverb's RateLimiterInfo), for `dfc monitor`.
  const RateLimiterInfo info = limiter_.Info(now);
  for (const auto& [kind, stats] :
       {std::pair{"insert", info.insert_stats}, std::pair{"sample", info.sample_stats}}) {
    const std::string prefix = std::string("limiter_") + kind;
    s.metrics.emplace_back(prefix + "_calls", static_cast<double>(stats.completed));
    s.metrics.emplace_back(prefix + "_limited", static_cast<double>(stats.limited));
    s.metrics.emplace_back(prefix + "_blocked_s", stats.completed_wait_s + stats.pending_wait_s);
    s.metrics.emplace_back(prefix + "_pending", stats.pending ? 1.0 : 0.0);
  }
  int listed = 0;
  for (const auto& [id, a] : actors_) {
    if (listed++ == kMaxActorRowsInStatus) break;
    s.metrics.emplace_back("seq/" + std::to_string(id), static_cast<double>(a.next_seq));
  }
  s.last_error = counters_.last_error;
  return s;
}

void ReplayProcess::PublishStatus(const std::string& state) {
  const auto now = std::chrono::steady_clock::now();
  const double dt = SecondsBetween(last_status_, now);
  if (dt > 0) {
    insert_rate_ =
        static_cast<double>(counters_.transitions_inserted - inserted_at_last_status_) / dt;
  }
  inserted_at_last_status_ = counters_.transitions_inserted;
  last_status_ = now;
  announced_can_insert_ = !online_ || limiter_.CanInsert(1);
  // Best effort: a status that fails to go out is replaced by the next one.
  static_cast<void>(status_->Write(MakeStatus(state)));
}

Status ReplayProcess::Run(const std::atomic<bool>& stop) {
  while (!stop.load()) {
    DFC_RETURN_IF_ERROR(Poll(std::chrono::milliseconds(5)).status());
  }
  PublishStatus("stopping");
  DFC_RETURN_IF_ERROR(Snapshot());
  PublishStatus("stopped");
  if (options_.print_summary) std::fprintf(stderr, "replay: stopped; %s\n", Summary().c_str());
  return Status::Ok();
}

std::string ReplayProcess::Summary() const {
  const ReplayCounters& c = counters_;
  char line[400];
  std::snprintf(line, sizeof(line),
                "transitions_inserted %lld batches_served %lld rejected %lld duplicates %lld "
                "gaps %lld restarts %lld over_limit %lld limiter_inserts %lld limiter_samples %lld",
                static_cast<long long>(c.transitions_inserted),
                static_cast<long long>(c.batches_served), static_cast<long long>(c.rejected),
                static_cast<long long>(c.duplicates), static_cast<long long>(c.gaps),
                static_cast<long long>(c.restarts), static_cast<long long>(c.over_limit),
                static_cast<long long>(limiter_.state().inserts),
                static_cast<long long>(limiter_.state().samples));
  return line;
}

}  // namespace dfc::replay
