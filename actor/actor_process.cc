#include "actor/actor_process.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <thread>

#include "actor/actor_seeds.h"
#include "actor/envs/registry.h"
#include "actor/rollout.h"
#include "common/clock.h"
#include "common/nn/isa.h"
#include "common/nn/precision_notice.h"

namespace dfc::actor {
namespace {

using Clock = std::chrono::steady_clock;

// A failed Write is tried again after this long (the topic's blocking time has just passed).
constexpr auto kRetryAfter = std::chrono::milliseconds(100);
// Re-sends per Poll: a new epoch's backlog goes out in slices, so that the transitions topic's
// history (256 per actor) is not overrun and collecting goes on meanwhile.
constexpr int kResendPerPoll = 32;
// How often the kept batches are scanned for ones lost in flight.
constexpr auto kStaleScanEvery = std::chrono::milliseconds(200);

double MetricOr(const transport::ProcessStatus& s, const char* name, double fallback) {
  for (const auto& [k, v] : s.metrics) {
    if (k == name) return v;
  }
  return fallback;
}

}  // namespace

StatusOr<std::unique_ptr<ActorProcess>> ActorProcess::Make(ActorProcessOptions options,
                                                           transport::Bus& bus) {
  DFC_ASSIGN_OR_RETURN(auto env, MakeEnv(options.env));
  DFC_ASSIGN_OR_RETURN(auto eval_env, MakeEnv(options.env));
  if (options.batch_rows <= 0) return Status::Error("actor: batch_rows must be positive");
  if (options.resend_buffer <= 0) {
    return Status::Error(
        "actor: --resend-buffer must be at least 1 batch (it holds what the "
        "replay has not acknowledged yet)");
  }
  nn::MatmulPrecision fixed_precision = nn::MatmulPrecision::kFp32;
  if (!options.matmul_precision.empty() &&
      !nn::ParseMatmulPrecision(options.matmul_precision, &fixed_precision)) {
    return Status::Error("actor: --matmul-precision " + options.matmul_precision +
                         ": must be fp32 or bf16_inference (or left out: the learner's)");
  }
  std::unique_ptr<SentLog> sent_log;
  if (!options.sent_log.empty()) {
    DFC_ASSIGN_OR_RETURN(sent_log, SentLog::Open(options.sent_log));
  }
  std::unique_ptr<ActorProcess> a(
      new ActorProcess(std::move(options), std::move(env), std::move(eval_env)));
  a->precision_fixed_ = !a->options_.matmul_precision.empty();
  a->fixed_precision_ = fixed_precision;
  DFC_ASSIGN_OR_RETURN(a->weights_, bus.MakeSubscriber<transport::PolicyWeights>());
  DFC_ASSIGN_OR_RETURN(a->status_in_, bus.MakeSubscriber<transport::ProcessStatus>());
  DFC_ASSIGN_OR_RETURN(a->control_, bus.MakeSubscriber<transport::Control>());
  DFC_ASSIGN_OR_RETURN(a->eval_requests_, bus.MakeSubscriber<transport::EvalRequest>());
  DFC_ASSIGN_OR_RETURN(a->acks_, bus.MakeSubscriber<transport::ReplayAck>());
  DFC_ASSIGN_OR_RETURN(a->transitions_, bus.MakePublisher<transport::TransitionBatch>());
  DFC_ASSIGN_OR_RETURN(a->status_out_, bus.MakePublisher<transport::ProcessStatus>());
  DFC_ASSIGN_OR_RETURN(a->eval_results_, bus.MakePublisher<transport::EvalResult>());
  a->sent_log_ = std::move(sent_log);
  a->PublishStatus();
  return a;
}

ActorProcess::ActorProcess(ActorProcessOptions options, std::unique_ptr<Env> env,
                           std::unique_ptr<Env> eval_env)
    : options_(std::move(options)),
      env_(std::move(env)),
      eval_env_(std::move(eval_env)),
      rng_(ActorNoiseSeed(options_.seed, options_.id, options_.incarnation)),
      episode_seed_(ActorEpisodeSeed(options_.seed, options_.id, options_.incarnation)),
      resend_(options_.resend_buffer),
      start_(std::chrono::steady_clock::now()),
      learner_last_seen_(start_),
      weights_time_(start_),
      last_status_(start_) {
  const EnvSpec& spec = env_->spec();
  obs_.resize(spec.obs_dim);
  next_obs_.resize(spec.obs_dim);
  action_.resize(spec.action_dim);
  batch_.obs_dim = spec.obs_dim;
  batch_.action_dim = spec.action_dim;
  batch_.actor_id = options_.id;
  batch_.incarnation = options_.incarnation;
  // Every column's capacity for a full batch, so that appends between flushes do not allocate.
  const ColumnDims dims{.obs = static_cast<std::size_t>(spec.obs_dim),
                        .action = static_cast<std::size_t>(spec.action_dim)};
  const auto rows = static_cast<std::size_t>(options_.batch_rows);
#define DFC_RESERVE_COLUMN(name, width) batch_.name.reserve(rows* dims.width);
  DFC_TRANSITION_COLUMNS(DFC_RESERVE_COLUMN)
#undef DFC_RESERVE_COLUMN
}

void ActorProcess::ReadWeights() {
  weights_inbox_.clear();
  weights_->Take(weights_inbox_, 16);
  for (transport::PolicyWeights& w : weights_inbox_) {
    const EnvSpec& spec = env_->spec();
    if (w.version <= policy_version_) continue;  // not newer than what we act with
    if (w.obs_dim != spec.obs_dim || w.action_dim != spec.action_dim) {
      ++counters_.weights_rejected;
      counters_.last_error = "weights v" + std::to_string(w.version) + " are for obs " +
                             std::to_string(w.obs_dim) + " / action " +
                             std::to_string(w.action_dim) + "; " + spec.name + " has " +
                             std::to_string(spec.obs_dim) + " / " + std::to_string(spec.action_dim);
      continue;
    }
    // Layout id and kind first: a message that lies about them must not size a network.
    if (Status s = transport::Validate(w, w.weights.size()); !s.ok()) {
      ++counters_.weights_rejected;
      counters_.last_error = s.message();
      continue;
    }
    std::unique_ptr<LearnedPolicy> fresh;
    LearnedPolicy* target = policy_.get();
    if (!policy_ || w.layout_id != policy_layout_) {
      fresh = MakeLearnedPolicy(w.kind, spec.obs_dim, spec.action_dim, w.hidden, w.layer_norm);
      target = fresh.get();
    }
    if (w.weights.size() != target->weight_count()) {
      ++counters_.weights_rejected;
      counters_.last_error = "weights v" + std::to_string(w.version) + ": " +
                             std::to_string(w.weights.size()) + " values, the " +
                             PolicyKindName(w.kind) + " network of their layout has " +
                             std::to_string(target->weight_count());
      continue;
    }
    if (Status s = target->SetWeights(w.weights.data(), w.weights.size()); !s.ok()) {
      ++counters_.weights_rejected;
      counters_.last_error = s.message();
      continue;
    }
    if (fresh) {
      policy_ = std::move(fresh);
      policy_layout_ = w.layout_id;
    }
    policy_version_ = w.version;
    weights_time_ = std::chrono::steady_clock::now();
    ++counters_.weights_adopted;
    AdoptNoise(w.exploration_noise, w.version);
    AdoptPrecision(w);
  }
}

void ActorProcess::Log(const std::string& line) const {
  if (options_.log) {
    options_.log(line);
  } else {
    std::fprintf(stderr, "%s\n", line.c_str());
  }
}

void ActorProcess::AdoptPrecision(const transport::PolicyWeights& w) {
  const auto carried = static_cast<nn::MatmulPrecision>(w.matmul_precision);
  const nn::MatmulPrecision requested = precision_fixed_ ? fixed_precision_ : carried;
  const std::string id = "actor " + std::to_string(options_.id) + ": ";
  if (static_cast<int>(requested) != requested_precision_) {
    requested_precision_ = static_cast<int>(requested);
    policy_->set_matmul_precision(requested);
    precision_text_ = nn::DescribePrecision(requested);
    // fp32 from the weights is what every actor did before bf16: nothing to say. bf16, or a
    // precision of the actor's own, is said once per change.
    if (requested != nn::MatmulPrecision::kFp32 || precision_fixed_) {
      const std::string v = std::to_string(w.version);
      Log(id + "acts (evaluations too) in " + precision_text_ +
          (precision_fixed_ ? " (--matmul-precision; the learner's weights v" + v + " carry " +
                                  nn::MatmulPrecisionName(carried) + ")"
                            : " (from the learner's weights v" + v + ")"));
    }
    if (auto notice = nn::TakePrecisionFallbackNotice(requested)) Log(id + *notice);
  } else if (policy_->matmul_precision() != nn::EffectivePrecision(requested)) {
    policy_->set_matmul_precision(requested);  // a fresh network of a new layout
  }
  // The learner's numerics and ours differ when its kernel set or effective precision does.
  if (!w.learner_precision.empty() && w.learner_precision != precision_text_ &&
      w.learner_precision != learner_precision_warned_) {
    learner_precision_warned_ = w.learner_precision;
    Log(id + "warning: the learner runs " + w.learner_precision + ", this actor runs " +
        precision_text_ +
        ": its actions differ from the learner's own for the same weights and noise (run both on "
        "one kernel set: CPUs alike, DFC_KERNELS alike; without --matmul-precision an actor "
        "takes the run's)");
  }
}

void ActorProcess::AdoptNoise(double carried, std::int64_t version) {
  if (carried == carried_noise_) return;  // said already
  carried_noise_ = carried;
  const bool fixed = options_.exploration_noise >= 0;
  noise_ = fixed ? options_.exploration_noise : carried;
  char line[200];
  if (fixed) {
    std::snprintf(line, sizeof(line),
                  "actor %u: explores with noise std %g (--noise; the learner's weights v%lld "
                  "carry %g)",
                  options_.id, noise_, static_cast<long long>(version), carried);
  } else {
    std::snprintf(line, sizeof(line),
                  "actor %u: explores with noise std %g (from the learner's weights v%lld)",
                  options_.id, noise_, static_cast<long long>(version));
  }
  if (options_.log) {
    options_.log(line);
  } else {
    std::fprintf(stderr, "%s\n", line);
  }
}

void ActorProcess::ReadStatus() {
  status_inbox_.clear();
  status_in_->Take(status_inbox_, 256);
  for (const transport::ProcessStatus& s : status_inbox_) {
    if (s.role == "learner") {
      learner_seen_ = true;
      learner_last_seen_ = std::chrono::steady_clock::now();
      learner_collect_ = MetricOr(s, "collect", 0.0) != 0.0 && s.state != "stopped";
    } else if (s.role == "replay") {
      replay_seen_ = true;
      replay_can_insert_ = MetricOr(s, "can_insert", 1.0) != 0.0;
      // A fresh budget: our share of it, less what we sent that it has not counted yet (rows in
      // flight, and rows still in our batch).
      const double actors = std::max(1.0, MetricOr(s, "actors", 1.0));
      // In flight: what the replay had not ingested by its last ack (every such batch is kept);
      // before any ack, only our partial batch (nothing says what arrived).
      const double in_flight =
          batch_.rows + (ack_seen_ ? static_cast<double>(resend_.RowsAbove(ingested_seq_)) : 0.0);
      // A replay that says it is still offline announces no limit, and an actor that saw the
      // learner's collect flag before the replay saw the learner's first online request would
      // spend that (measured: 258 transitions over the limit in one run under load). So an
      // offline replay's budget is none; its first online status (within ~5 ms of traffic)
      // brings the real one. A status without "online" (not a dfc replay) keeps its budget.
      const bool replay_offline = MetricOr(s, "online", -1.0) == 0.0;
      insert_budget_ =
          replay_offline ? 0.0 : MetricOr(s, "insert_budget", 1e9) / actors - in_flight;
      sent_since_budget_ = 0;
    }
  }
}

bool ActorProcess::ReadControl() {
  control_inbox_.clear();
  control_->Take(control_inbox_, 16);
  for (const transport::Control& c : control_inbox_) {
    if (c.generation <= control_generation_) continue;  // each generation acts once
    control_generation_ = c.generation;
    if (c.command == transport::Command::kPause) paused_by_control_ = true;
    if (c.command == transport::Command::kResume) paused_by_control_ = false;
    if (c.command == transport::Command::kStop) return false;
  }
  return true;
}

Status ActorProcess::MaybeEvaluate() {
  eval_inbox_.clear();
  eval_requests_->Take(eval_inbox_, 16);
  transport::EvalRequest& pending = pending_eval_;
  for (const transport::EvalRequest& r : eval_inbox_) {
    if (r.request_id > eval_request_done_ && r.request_id >= pending.request_id) pending = r;
  }
  if (pending.request_id <= eval_request_done_ || !policy_ ||
      policy_version_ < pending.min_policy_version) {
    return Status::Ok();  // nothing asked, or our weights are older than asked: wait for newer
  }
  state_ = "evaluating";
  const DeterministicScope deterministic(*policy_);
  // The status keeps flowing while the episodes run: the learner counts an actor silent for
  // actor_silence_s (5 s) as gone and drops what it owes, and a manipulation evaluation (5
  // episodes of 500 arm steps at a few hundred steps/s) runs far longer than that.
  const StepObserver keep_status_alive = [this](const float*, const float*, const StepResult&,
                                                const float*) {
    if (SecondsSince(last_status_) >= options_.status_every_s) PublishStatus();
  };
  const EvalSummary s =
      Evaluate(*eval_env_, *policy_, std::max(1, pending.episodes),
               ActorEvalSeed(pending.seed, options_.id), nullptr, {}, keep_status_alive);
  transport::EvalResult r;
  r.actor_id = options_.id;
  r.request_id = pending.request_id;
  r.policy_version = policy_version_;
  r.episodes = s.episodes;
  for (const EpisodeResult& e : s.results) {
    r.successes += e.success ? 1 : 0;
    r.return_sum += e.episode_return;
    r.return_sq_sum += e.episode_return * e.episode_return;
    r.length_sum += e.length;
  }
  eval_request_done_ = pending.request_id;
  ++counters_.evaluations;
  return eval_results_->Write(r);
}

Status ActorProcess::Flush(bool final) {
  if (batch_.rows == 0) return Status::Ok();
  const bool keep = !resend_.full();
  if (!keep && !final) return Status::Ok();  // backlog: the rows wait in batch_ for room
  batch_.seq = next_seq_++;
  batch_.policy_version = policy_version_;
  transport::Seal(batch_);
  const Clock::time_point now = Clock::now();
  const Status s = transitions_->Write(batch_);
  if (keep) {
    ResendBuffer::Entry& e = resend_.Keep(batch_, now);
    if (!s.ok()) {
      e.due = true;  // kept: tried again after kRetryAfter
      resend_pending_ = true;
    }
  }
  if (s.ok()) {
    ++counters_.batches_sent;
  } else {
    ++counters_.send_failures;
    counters_.last_error = "transitions: " + s.message() + " (kept; it is sent again)";
  }
  if (sent_log_) DFC_RETURN_IF_ERROR(sent_log_->Record(batch_));
  batch_.Clear();
  return Status::Ok();
}

void ActorProcess::ReadAcks() {
  ack_inbox_.clear();
  acks_->Take(ack_inbox_, 16);
  for (const transport::ReplayAck& ack : ack_inbox_) {
    std::int64_t durable = -1;
    std::int64_t ingested = -1;
    for (const transport::AckEntry& e : ack.entries) {
      if (e.actor_id == options_.id && e.incarnation == options_.incarnation) {
        durable = e.durable_seq;
        ingested = e.ingested_seq;
        break;
      }
    }
    const bool new_epoch = !ack_seen_ || ack.epoch != ack_epoch_;
    ack_seen_ = true;
    ack_epoch_ = ack.epoch;
    if (new_epoch) {
      // A replay that restarted holds what its snapshot and log recovered, no more: what it
      // says now, even below what the old one said.
      durable_seq_ = durable;
      ingested_seq_ = ingested;
    } else {
      durable_seq_ = std::max(durable_seq_, durable);
      ingested_seq_ = std::max(ingested_seq_, ingested);
    }
    resend_.DropThrough(durable_seq_);
    if (new_epoch) {
      // Everything kept is above durable_seq_ now: all of it goes again, oldest first.
      for (int i = 0; i < resend_.size(); ++i) {
        resend_.at(i).due = true;
        resend_.at(i).last_sent = Clock::time_point{};
      }
      resend_pending_ = !resend_.empty();
    }
  }
}

void ActorProcess::Resend() {
  const Clock::time_point now = Clock::now();
  const bool scan_stale =
      ack_seen_ && ingested_seq_ > durable_seq_ && now - last_stale_scan_ >= kStaleScanEvery;
  if (!resend_pending_ && !scan_stale) return;
  if (scan_stale) last_stale_scan_ = now;
  const auto stale_after = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(options_.resend_after_s));
  bool pending = false;
  int sent = 0;
  for (int i = 0; i < resend_.size(); ++i) {
    ResendBuffer::Entry& e = resend_.at(i);
    // Lost in flight: a later seq was ingested, this one is still not durable after a while.
    const bool lost =
        static_cast<std::int64_t>(e.batch.seq) < ingested_seq_ && now - e.last_sent >= stale_after;
    const bool due = e.due && now - e.last_sent >= kRetryAfter;
    if (!due && !lost) {
      pending = pending || e.due;
      continue;
    }
    if (sent == kResendPerPoll) {
      pending = true;
      break;
    }
    ++sent;
    e.last_sent = now;
    if (const Status s = transitions_->Write(e.batch); !s.ok()) {
      e.due = true;
      pending = true;
      ++counters_.send_failures;
      counters_.last_error = "transitions (re-send): " + s.message() + " (kept; tried again)";
      break;  // the topic is blocked: try again later, not now for every kept batch
    }
    e.due = false;
    ++counters_.resent;
  }
  resend_pending_ = pending;
}

Status ActorProcess::CollectStep() {
  if (!episode_running_) {
    env_->Reset(episode_seed_++, obs_.data());
    episode_running_ = true;
    episode_return_ = 0;
  }
  policy_->Act(obs_.data(), action_.data(), rng_);
  if (noise_ > 0) {
    for (float& a : action_) {
      a = std::clamp(static_cast<float>(a + noise_ * rng_.Normal()), -1.0f, 1.0f);
    }
  }
  const StepResult r = env_->Step(action_.data(), next_obs_.data());
  const bool end = r.terminated || r.truncated;
  batch_.Append({.observations = obs_.data(),
                 .actions = action_.data(),
                 .rewards = r.reward,
                 .next_observations = next_obs_.data(),
                 .masks = r.terminated ? 0.0f : 1.0f,
                 .terminals = end ? 1.0f : 0.0f});
  ++counters_.env_steps;
  ++sent_since_budget_;
  episode_return_ += r.reward;
  obs_.swap(next_obs_);
  if (end) {
    episode_running_ = false;
    ++counters_.episodes;
    counters_.successes += r.success ? 1 : 0;
    counters_.last_return = episode_return_;
  }
  if (end || batch_.rows >= options_.batch_rows) return Flush();
  return Status::Ok();
}

std::string ActorProcess::DecideState() const {
  if (!policy_) return "waiting";  // no weights yet
  if (paused_by_control_) return "paused";
  if (learner_seen_ && SecondsSince(learner_last_seen_) > options_.stale_after_s) return "stale";
  if (!learner_collect_) return "idle";  // the learner is not collecting (offline phase)
  if (!replay_seen_) return "waiting";   // no replay heard yet: its insert budget is unknown
  if (resend_.full()) return "backlog";  // nothing is dropped: wait for the replay's acks
  if (!replay_can_insert_ || sent_since_budget_ >= insert_budget_) return "throttled";
  return "running";
}

StatusOr<bool> ActorProcess::Poll(std::chrono::milliseconds idle_wait) {
  ReadWeights();
  ReadAcks();
  ReadStatus();
  Resend();
  if (!ReadControl()) {
    DFC_RETURN_IF_ERROR(Flush(/*final=*/true));
    state_ = "stopped";
    PublishStatus();
    return false;
  }
  DFC_RETURN_IF_ERROR(MaybeEvaluate());
  const std::string before = state_;
  state_ = DecideState();
  if (state_ == "backlog" && before != "backlog") {
    counters_.last_error = "the replay has not acknowledged " + std::to_string(resend_.size()) +
                           " batches (--resend-buffer is full): collecting stops until it does; "
                           "check that the replay runs and publishes acks (dfc monitor: its "
                           "state and wal_lag_ms)";
  } else if (before == "backlog" && state_ != "backlog" &&
             counters_.last_error.rfind("the replay has not acknowledged", 0) == 0) {
    counters_.last_error.clear();  // acks freed room: the backlog is over
  }
  if (state_ == "running") {
    DFC_RETURN_IF_ERROR(CollectStep());
  } else {
    DFC_RETURN_IF_ERROR(Flush());  // do not sit on collected data while paused
    status_in_->Wait(idle_wait);
  }
  if (SecondsSince(last_status_) >= options_.status_every_s) PublishStatus();
  return true;
}

Status ActorProcess::Run(const std::atomic<bool>& stop) {
  while (!stop.load(std::memory_order_relaxed)) {
    DFC_ASSIGN_OR_RETURN(auto more, Poll());
    if (!more) return Status::Ok();
  }
  DFC_RETURN_IF_ERROR(Flush(/*final=*/true));
  state_ = "stopped";
  PublishStatus();
  return Status::Ok();
}

void ActorProcess::PublishStatus() {
  const double dt = SecondsSince(last_status_);
  if (dt > 0) steps_per_s_ = static_cast<double>(counters_.env_steps - steps_at_last_status_) / dt;
  steps_at_last_status_ = counters_.env_steps;
  last_status_ = std::chrono::steady_clock::now();
  transport::ProcessStatus s;
  s.role = "actor";
  s.id = options_.id;
  s.incarnation = options_.incarnation;
  s.host = options_.host;
  s.pid = options_.pid;
  s.state = state_;
  s.steps = counters_.env_steps;
  s.policy_version = policy_version_;
  s.time_s = SecondsSince(start_);
  const double success_rate =
      counters_.episodes > 0 ? 100.0 * counters_.successes / counters_.episodes : 0.0;
  s.metrics = {
      {"env_steps_per_s", steps_per_s_},
      {"episodes", static_cast<double>(counters_.episodes)},
      {"success", success_rate},
      {"last_return", counters_.last_return},
      {"batches_sent", static_cast<double>(counters_.batches_sent)},
      {"send_failures", static_cast<double>(counters_.send_failures)},
      {"weights_adopted", static_cast<double>(counters_.weights_adopted)},
      {"weights_rejected", static_cast<double>(counters_.weights_rejected)},
      {"weights_age_s", policy_ ? SecondsSince(weights_time_) : -1.0},
      {"exploration_noise", noise_},
      {"bf16",
       policy_ && policy_->matmul_precision() == nn::MatmulPrecision::kBf16Inference ? 1.0 : 0.0},
      {"kernel_set", static_cast<double>(nn::ActiveIsa())},
      {"evaluations", static_cast<double>(counters_.evaluations)},
      {"resent", static_cast<double>(counters_.resent)},
      {"unacked", static_cast<double>(resend_.size())},
      {"backlog_full", resend_.full() ? 1.0 : 0.0},
      {"simulator_warnings", static_cast<double>(env_->simulator_warnings())}};
  s.last_error = counters_.last_error;
  static_cast<void>(status_out_->Write(s));  // best effort: the next status replaces it
}

}  // namespace dfc::actor
