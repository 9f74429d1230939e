#include "replay/replay_process.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>

#include "common/transport/topic_traits.h"
#include "replay/snapshot.h"
#include "replay/wal_codec.h"

namespace dfc::replay {
namespace {

constexpr int kMaxTakePerPoll = 64;
// A log writer that failed is replaced at most this often (each Open scans its last segment).
constexpr double kReopenLogEveryS = 0.2;
// While online, a status with a fresh insert budget at most this often after traffic.
constexpr double kBudgetStatusEveryS = 0.005;
// Outstanding credits never exceed the sample-batch topic's history: more batches in flight than
// the learner's reader keeps would overwrite ones it has not taken yet.
constexpr int kMaxCredits = transport::TopicTraits<transport::SampleBatch>::kDepth;

double SecondsBetween(std::chrono::steady_clock::time_point a,
                      std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// A replay incarnation's ack epoch: random (the OS's entropy, so two incarnations started in the
// same second differ), never 0 (an actor's "no replay seen yet").
std::uint64_t DrawEpoch() {
  std::random_device entropy;
  std::uint64_t epoch = 0;
  while (epoch == 0) {
    epoch = (static_cast<std::uint64_t>(entropy()) << 32) ^ static_cast<std::uint64_t>(entropy());
  }
  return epoch;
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
  DFC_ASSIGN_OR_RETURN(s->ack_out_, bus.MakePublisher<transport::ReplayAck>());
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
  epoch_ = DrawEpoch();
  ack_.replay_id = options_.id;
  ack_.epoch = epoch_;
  ack_.durable = !options_.wal.dir.empty();
}

Status ReplayProcess::LoadOffline(const Dataset& dataset) { return table_->LoadOffline(dataset); }

StatusOr<bool> ReplayProcess::Restore() {
  bool restored = false;
  RateLimiter::State state;
  if (!options_.snapshot_path.empty() && std::filesystem::exists(options_.snapshot_path)) {
    SequenceState sequence;
    DFC_RETURN_IF_ERROR(ReadTableSnapshot(options_.snapshot_path, *table_, &state, &sequence));
    DFC_RETURN_IF_ERROR_CTX(streams_.FromProto(sequence), options_.snapshot_path);
    covered_lsn_ = sequence.wal_lsn();
    acked_durable_lsn_ = covered_lsn_;
    restored = true;
  }
  if (!options_.wal.dir.empty() && !log_read_) {
    DFC_RETURN_IF_ERROR(OpenLog());
    restored = restored || counters_.wal_recovered > 0;
  }
  if (!restored) return false;
  // The limiter counts online transitions; recentre its cursor so a restored replay serves at
  // once (replay/rate_limiter.h's restore rule) instead of waiting for new inserts forever. The
  // rows replayed from the log count as received (kRecentre's items are the table's appends).
  limiter_.Restore(state, table_->total_appended(), RestoreMode::kRecentre);
  online_ = state.inserts > 0;
  return true;
}

Status ReplayProcess::OpenLog() {
  std::uint64_t last_lsn = covered_lsn_;
  Status decode_error = Status::Ok();
  DFC_ASSIGN_OR_RETURN_CTX(
      const WalRecoveryReport report,
      RecoverWal(options_.wal.dir, covered_lsn_,
                 [&](const WalKey& key, std::uint64_t lsn, const std::uint8_t* payload,
                     std::size_t bytes) {
                   last_lsn = std::max(last_lsn, lsn);
                   if (Status s = DecodeWalPayload(key, payload, bytes, recovered_); !s.ok()) {
                     decode_error = s;  // the CRC passed: a foreign file or a bug; keep going
                     return;
                   }
                   Ingest(recovered_, lsn);
                   ++counters_.wal_recovered;
                 }),
      "replaying the write-ahead log " + options_.wal.dir);
  last_lsn = std::max(last_lsn, report.last_lsn);
  counters_.wal_torn += report.torn_tail;
  for (const WalLoss& loss : report.corrupt) {
    counters_.wal_corrupt_bytes += static_cast<std::int64_t>(loss.bytes);
  }
  // The recovery report: what came back, and what the damage cost (with offsets to look at).
  std::string line = "recovered " + std::to_string(counters_.wal_recovered) +
                     " batches from the log " + options_.wal.dir + " after LSN " +
                     std::to_string(covered_lsn_) + "; " + report.Describe();
  if (report.torn_tail > 0) {
    line += "; torn tail dropped at " + std::to_string(report.torn_tail_offset);
  }
  for (const WalLoss& loss : report.corrupt) {
    line += "; skipped " + std::to_string(loss.bytes) + " bytes at " + loss.segment + ":" +
            std::to_string(loss.offset);
  }
  if (!decode_error.ok()) line += "; a record did not decode: " + decode_error.message();
  std::fprintf(stderr, "replay: %s\n", line.c_str());
  if (report.torn_tail > 0 || !report.corrupt.empty() || !decode_error.ok()) {
    counters_.last_error = "write-ahead log: " + line;
  }
  log_read_ = true;
  last_logged_lsn_ = last_lsn;
  WalOptions wal = options_.wal;
  DFC_ASSIGN_OR_RETURN_CTX(wal_, WalWriter::Open(std::move(wal), last_lsn + 1),
                           "opening the write-ahead log " + options_.wal.dir);
  // What the log held survived the kill on disk (Open syncs it): durable.
  streams_.MarkDurable(wal_->durable_lsn());
  acked_durable_lsn_ = wal_->durable_lsn();
  return Status::Ok();
}

void ReplayProcess::ReopenLog(std::chrono::steady_clock::time_point now) {
  if (SecondsBetween(log_down_since_, now) < kReopenLogEveryS) return;
  log_down_since_ = now;
  // Open cuts the partial record the failed append left and syncs what came before it.
  auto reopened = WalWriter::Open(options_.wal, last_logged_lsn_ + 1);
  if (!reopened.ok()) {
    counters_.last_error =
        "write-ahead log " + options_.wal.dir +
        " is down, batches are refused until it reopens: " + reopened.status().message();
    return;
  }
  wal_ = std::move(reopened).value();
  streams_.MarkDurable(wal_->durable_lsn());
  acked_durable_lsn_ = wal_->durable_lsn();
  PublishAck();
}

Status ReplayProcess::Snapshot() {
  if (options_.snapshot_path.empty()) return Status::Ok();
  if (!options_.wal.dir.empty() && !log_read_) DFC_RETURN_IF_ERROR(OpenLog());
  // The snapshot covers every record logged so far; the next ones go to a new segment, so the
  // segments before it can be dropped once the snapshot is on disk.
  if (wal_ != nullptr) {
    DFC_RETURN_IF_ERROR_CTX(wal_->Rotate(), "rotating the write-ahead log for a snapshot");
  }
  const std::uint64_t covered = last_logged_lsn_;
  SequenceState sequence;
  streams_.ToProto(sequence);
  sequence.set_wal_lsn(covered);
  DFC_RETURN_IF_ERROR(
      WriteTableSnapshot(*table_, options_.snapshot_path, &limiter_, "online", &sequence));
  covered_lsn_ = covered;
  streams_.MarkAllDurable();
  if (wal_ != nullptr) {
    DFC_RETURN_IF_ERROR_CTX(wal_->DropThrough(covered),
                            "dropping the log segments the snapshot covers");
  }
  ++counters_.snapshots;
  last_snapshot_ = std::chrono::steady_clock::now();
  PublishAck();  // everything held is durable now
  return Status::Ok();
}

void ReplayProcess::Ingest(const transport::TransitionBatch& b, std::uint64_t recovered_lsn) {
  ++counters_.batches_received;
  if (Status s = transport::Validate(b, options_.obs_dim, options_.action_dim); !s.ok()) {
    ++counters_.rejected;
    counters_.last_error = s.message();
    return;
  }
  const SeqVerdict verdict = streams_.Check(b.actor_id, b.incarnation, b.seq);
  if (verdict.kind == SeqVerdict::kStale) {  // a stale process from before a restart
    ++counters_.rejected;
    counters_.last_error = "transitions from actor " + std::to_string(b.actor_id) +
                           " incarnation " + std::to_string(b.incarnation) + " after incarnation " +
                           std::to_string(verdict.newest_incarnation);
    return;
  }
  if (verdict.kind == SeqVerdict::kDuplicate) {
    ++counters_.duplicates;
    return;
  }
  // The log first: a batch becomes sampleable only once a restarted replay would have it too.
  std::uint64_t lsn = recovered_lsn;
  if (recovered_lsn == 0 && !options_.wal.dir.empty()) {
    Status refused = Status::Ok();
    if (wal_ == nullptr) {
      refused = Status::Error("it is down after an error, reopening");
    } else {
      // Straight from the validated batch's columns, its CRC derived from the batch's checksum.
      auto appended = AppendTransitionBatch(*wal_, b);
      if (appended.ok()) {
        lsn = *appended;
        last_logged_lsn_ = lsn;
      } else {
        // The writer refuses every call after an I/O error: a new one takes over (ReopenLog).
        refused = appended.status();
        wal_.reset();
        log_down_since_ = std::chrono::steady_clock::time_point{};
      }
    }
    if (!refused.ok()) {
      ++counters_.wal_failed;
      counters_.last_error = "write-ahead log " + options_.wal.dir + ": " + refused.message() +
                             " (the batch was not ingested; its actor re-sends it; check the "
                             "disk holding the log)";
      return;
    }
  }
  if (verdict.new_incarnation) ++counters_.restarts;
  counters_.gaps += static_cast<std::int64_t>(verdict.skipped);
  if (verdict.kind == SeqVerdict::kFill) {
    --counters_.gaps;
    ++counters_.gaps_filled;
  }
  streams_.Accept(verdict, b.actor_id, b.incarnation, b.seq, b.rows, lsn);
  const auto now = std::chrono::steady_clock::now();
  last_seen_[b.actor_id] = now;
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
    limiter_.Insert(b.rows, now);
  }
  counters_.transitions_inserted += b.rows;
}

Status ReplayProcess::SyncLog(std::chrono::steady_clock::time_point now) {
  if (wal_ == nullptr) return Status::Ok();
  DFC_RETURN_IF_ERROR_CTX(wal_->MaybeSync(now), "syncing the write-ahead log " + options_.wal.dir);
  const std::uint64_t durable = wal_->durable_lsn();
  if (durable != acked_durable_lsn_) {
    streams_.MarkDurable(durable);
    acked_durable_lsn_ = durable;
    PublishAck();
  }
  return Status::Ok();
}

void ReplayProcess::PublishAck() {
  streams_.FillAck(!options_.wal.dir.empty(), ack_.entries);
  ++counters_.acks;
  // Best effort, like the status: the next ack carries the same (or newer) watermarks.
  static_cast<void>(ack_out_->Write(ack_));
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
  if (!options_.wal.dir.empty() && !log_read_) DFC_RETURN_IF_ERROR(OpenLog());
  if (log_read_ && wal_ == nullptr) ReopenLog(std::chrono::steady_clock::now());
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
  DFC_RETURN_IF_ERROR(SyncLog(now));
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
  for (const auto& [id, seen] : last_seen_) active += SecondsBetween(seen, now) < 5.0;
  s.metrics = {{"size", static_cast<double>(table_->size())},
               {"offline_rows", static_cast<double>(table_->offline_rows())},
               {"online_rows", static_cast<double>(table_->total_appended())},
               {"inserts_per_s", insert_rate_},
               {"batches_served", static_cast<double>(counters_.batches_served)},
               {"requests", static_cast<double>(counters_.requests)},
               {"rejected", static_cast<double>(counters_.rejected)},
               {"duplicates", static_cast<double>(counters_.duplicates)},
               {"gaps", static_cast<double>(counters_.gaps)},
               {"gaps_filled", static_cast<double>(counters_.gaps_filled)},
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
  // The log (docs/running.md: what the replay's log costs and holds). Per-actor sequence state
  // is in the ack (dfc_replay_ack), which has room for any number of actors.
  s.metrics.emplace_back("wal", wal_ != nullptr ? 1.0 : 0.0);
  s.metrics.emplace_back("wal_bytes", wal_ ? static_cast<double>(wal_->bytes()) : 0.0);
  s.metrics.emplace_back("wal_lag_ms", wal_ ? wal_->lag_ms(now) : 0.0);
  s.metrics.emplace_back("wal_syncs", wal_ ? static_cast<double>(wal_->syncs()) : 0.0);
  s.metrics.emplace_back("wal_failed", static_cast<double>(counters_.wal_failed));
  s.metrics.emplace_back("wal_recovered", static_cast<double>(counters_.wal_recovered));
  s.metrics.emplace_back("wal_torn", static_cast<double>(counters_.wal_torn));
  s.metrics.emplace_back("wal_corrupt_bytes", static_cast<double>(counters_.wal_corrupt_bytes));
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
  PublishAck();  // the actors' insert-budget accounting reads the ack's ingested_seq
}

Status ReplayProcess::Run(const std::atomic<bool>& stop) {
  while (!stop.load()) {
    DFC_RETURN_IF_ERROR(Poll(std::chrono::milliseconds(5)).status());
  }
  PublishStatus("stopping");
  if (wal_ != nullptr) DFC_RETURN_IF_ERROR_CTX(wal_->Sync(), "syncing the write-ahead log");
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
                "gaps %lld gaps_filled %lld restarts %lld over_limit %lld limiter_inserts %lld "
                "limiter_samples %lld wal_recovered %lld wal_failed %lld",
                static_cast<long long>(c.transitions_inserted),
                static_cast<long long>(c.batches_served), static_cast<long long>(c.rejected),
                static_cast<long long>(c.duplicates), static_cast<long long>(c.gaps),
                static_cast<long long>(c.gaps_filled), static_cast<long long>(c.restarts),
                static_cast<long long>(c.over_limit),
                static_cast<long long>(limiter_.state().inserts),
                static_cast<long long>(limiter_.state().samples),
                static_cast<long long>(c.wal_recovered), static_cast<long long>(c.wal_failed));
  return line;
}

}  // namespace dfc::replay
