#include "learner/learner_process.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>
#include <utility>

#include "common/atomic_file.h"
#include "common/checkpoint/checkpoint_io.h"
#include "learner/agent_checkpoint.h"
#include "learner/agent_options.h"
#include "learner/config.h"
#include "learner/policy_export.h"

namespace dfc::learner {
namespace {

double Since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

constexpr double kCreditRefreshS = 2.0;  // re-ask for credits a restarted replay forgot

std::int64_t ReadVersionFile(const std::string& path) {
  std::ifstream in(path);
  std::int64_t v = 0;
  if (in >> v) return v;
  return 0;
}

}  // namespace

LearnerProcess::LearnerProcess(LearnerProcessOptions options)
    : options_(std::move(options)),
      start_(std::chrono::steady_clock::now()),
      last_status_(start_),
      window_start_(start_) {}

StatusOr<std::unique_ptr<LearnerProcess>> LearnerProcess::Make(LearnerProcessOptions options,
                                                               transport::Bus& bus) {
  namespace fs = std::filesystem;
  if (options.obs_dim <= 0 || options.action_dim <= 0) {
    return Status::Error("learner: obs_dim and action_dim must be positive");
  }
  if (options.prefetch < 1 || options.prefetch > 8) {
    return Status::Error("learner: prefetch must be 1..8 (the sample-batch topic keeps 8)");
  }
  std::unique_ptr<LearnerProcess> l(new LearnerProcess(std::move(options)));
  LearnerProcessOptions& o = l->options_;
  l->total_steps_ = o.offline_steps + o.online_steps;
  const AgentOptions agent_options = AgentOptionsFromConfig(o.config, o.obs_dim, o.action_dim);
  auto agent = MakeAgent(agent_options);
  if (!agent.ok()) return agent.status();
  l->agent_ = std::move(agent).value();
  l->config_text_ = ToText(o.config);

#define DFC_LEARNER_ENDPOINT(member, factory) \
  {                                           \
    auto e = bus.factory();                   \
    if (!e.ok()) return e.status();           \
    l->member = std::move(e).value();         \
  }
  DFC_LEARNER_ENDPOINT(weights_, PolicyPublisher)
  DFC_LEARNER_ENDPOINT(requests_, SampleRequestPublisher)
  DFC_LEARNER_ENDPOINT(batches_, SampleBatchSubscriber)
  DFC_LEARNER_ENDPOINT(status_out_, StatusPublisher)
  DFC_LEARNER_ENDPOINT(status_in_, StatusSubscriber)
  DFC_LEARNER_ENDPOINT(control_, ControlSubscriber)
  DFC_LEARNER_ENDPOINT(eval_requests_, EvalRequestPublisher)
  DFC_LEARNER_ENDPOINT(eval_results_, EvalResultSubscriber)
#undef DFC_LEARNER_ENDPOINT

  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec) return Status::Error("cannot create " + o.out + ": " + ec.message());
  if (o.resume) {
    auto ckpt = checkpoint::ReadCheckpoint(o.out);
    if (!ckpt.ok()) return ckpt.status();
    DFC_RETURN_IF_ERROR(RestoreCheckpoint(*ckpt, *l->agent_, l->sampler_rng_));
    l->step_ = ckpt->step();
  } else {
    if (!o.init_from.empty()) {
      auto ckpt = checkpoint::ReadCheckpoint(o.init_from);
      if (!ckpt.ok()) return ckpt.status().WithContext("--init-from");
      const Status s = RestoreCheckpoint(*ckpt, *l->agent_, l->sampler_rng_);
      if (!s.ok()) {
        return s.WithContext("--init-from " + o.init_from +
                             ": the checkpoint does not fit this run's agent (give the same "
                             "--agent, presets and network sizes as the run that wrote it)");
      }
      l->step_ = ckpt->step();
    }
    DFC_RETURN_IF_ERROR(WriteRunConfigFile(o.config, (fs::path(o.out) / "config.txt").string()));
  }
  l->published_version_ = ReadVersionFile((fs::path(o.out) / "published_version").string());
  // The run's phases, for reports and plots (the offline -> online switch).
  DFC_RETURN_IF_ERROR(
      WriteFileAtomically((fs::path(o.out) / "phases.json").string(),
                          "{\"offline_steps\": " + std::to_string(o.offline_steps) +
                              ", \"online_steps\": " + std::to_string(o.online_steps) + "}\n"));
  const std::optional<std::int64_t> resume_at =
      o.resume ? std::optional<std::int64_t>(l->step_ + 1) : std::nullopt;
  auto metrics = logging::MetricsLog::Open(o.out, "metrics", o.resume, resume_at);
  if (!metrics.ok()) return metrics.status();
  l->metrics_log_ = std::make_unique<logging::MetricsLog>(std::move(metrics).value());
  auto eval = logging::MetricsLog::Open(o.out, "eval", o.resume, resume_at);
  if (!eval.ok()) return eval.status();
  l->eval_log_ = std::make_unique<logging::MetricsLog>(std::move(eval).value());

  const int b = agent_options.batch_size;
  l->batch_.rows = b;
  l->batch_.observations = AlignedBuffer<float>(static_cast<std::size_t>(b) * o.obs_dim);
  l->batch_.actions = AlignedBuffer<float>(static_cast<std::size_t>(b) * o.action_dim);
  l->batch_.rewards = AlignedBuffer<float>(b);
  l->batch_.next_observations = AlignedBuffer<float>(static_cast<std::size_t>(b) * o.obs_dim);
  l->batch_.masks = AlignedBuffer<float>(b);
  l->batch_.terminals = AlignedBuffer<float>(b);
  l->metrics_.reserve(16);
  l->PublishStatus("starting");
  return l;
}

Status LearnerProcess::Publish() {
  auto weights = OneStepPolicyWeights(*agent_);
  if (!weights.ok()) return weights.status();
  const AgentOptions& a = agent_->options();
  transport::PolicyWeights& w = outgoing_;
  // Strictly increasing, also after a restart from a checkpoint older than what was published.
  w.version = std::max(step_, published_version_ + 1);
  w.obs_dim = a.obs_dim;
  w.action_dim = a.action_dim;
  w.hidden = a.hidden;
  w.layer_norm = a.actor_layer_norm;
  w.weights.assign(weights->begin(), weights->end());
  transport::Seal(w);
  DFC_RETURN_IF_ERROR(weights_->Write(w));
  published_version_ = w.version;
  return WriteFileAtomically((std::filesystem::path(options_.out) / "published_version").string(),
                             std::to_string(published_version_) + "\n");
}

Status LearnerProcess::RequestCredits() {
  if (outstanding_ >= options_.prefetch) return Status::Ok();
  transport::SampleRequest r;
  r.learner_id = options_.id;
  r.request_seq = ++request_seq_;
  r.credits = options_.prefetch - outstanding_;
  r.batch_size = agent_->options().batch_size;
  r.online = online();
  DFC_RETURN_IF_ERROR(requests_->Write(r));
  outstanding_ = options_.prefetch;
  return Status::Ok();
}

void LearnerProcess::ReadStatusAndControl() {
  std::vector<transport::ProcessStatus> statuses;
  status_in_->Take(statuses, 256);
  for (const auto& s : statuses) {
    if (s.role != "actor") continue;
    actors_[s.id] = {s.state, s.incarnation};
    const bool gone = s.state == "stopped" || s.state == "failed";
    for (auto& [request, pending] : evals_) {
      auto it = pending.awaiting.find(s.id);
      if (it != pending.awaiting.end() && (gone || it->second != s.incarnation))
        pending.awaiting.erase(it);
    }
  }
  std::vector<transport::Control> controls;
  control_->Take(controls, 16);
  for (const auto& c : controls) {
    if (c.generation <= control_generation_) continue;
    control_generation_ = c.generation;
    if (c.command == transport::Command::kStop) stop_requested_ = true;
    if (c.command == transport::Command::kCheckpoint) {
      if (Status s = Checkpoint(); !s.ok()) last_error_ = s.message();
    }
  }
}

StatusOr<bool> LearnerProcess::NextBatch(const std::atomic<bool>& stop) {
  const int want = agent_->options().batch_size;
  auto waiting_since = std::chrono::steady_clock::now();
  auto last_refresh = waiting_since;
  for (;;) {
    batch_inbox_.clear();
    batches_->Take(batch_inbox_, 1);
    if (!batch_inbox_.empty()) {
      transport::SampleBatch& b = batch_inbox_.front();
      outstanding_ = std::max(0, outstanding_ - 1);
      if (Status s = transport::Validate(b, options_.obs_dim, options_.action_dim, want); !s.ok()) {
        ++batches_rejected_;
        last_error_ = s.message();
        DFC_RETURN_IF_ERROR(RequestCredits());
        continue;
      }
      if (b.seq > next_batch_seq_)
        batches_skipped_ += static_cast<std::int64_t>(b.seq - next_batch_seq_);
      next_batch_seq_ = b.seq + 1;
      const std::size_t n = static_cast<std::size_t>(want);
      std::memcpy(batch_.observations.data(), b.observations.data(),
                  sizeof(float) * n * options_.obs_dim);
      std::memcpy(batch_.actions.data(), b.actions.data(), sizeof(float) * n * options_.action_dim);
      std::memcpy(batch_.rewards.data(), b.rewards.data(), sizeof(float) * n);
      std::memcpy(batch_.next_observations.data(), b.next_observations.data(),
                  sizeof(float) * n * options_.obs_dim);
      std::memcpy(batch_.masks.data(), b.masks.data(), sizeof(float) * n);
      wait_s_ += Since(waiting_since);
      if (state_ != "running") state_ = "running";
      return true;
    }
    if (stop.load(std::memory_order_relaxed) || stop_requested_) return false;
    batches_->Wait(std::chrono::milliseconds(20));
    if (Since(waiting_since) > 0.5) state_ = "waiting";  // on the replay (or its limiter)
    if (Since(last_refresh) > kCreditRefreshS) {
      // A replay that restarted has forgotten our credits: ask again (it caps them).
      outstanding_ = 0;
      DFC_RETURN_IF_ERROR(RequestCredits());
      last_refresh = std::chrono::steady_clock::now();
    }
    ReadStatusAndControl();
    DFC_RETURN_IF_ERROR(CollectEvalResults(false));
    if (Since(last_status_) >= options_.status_every_s) PublishStatus(state_);
  }
}

Status LearnerProcess::RequestEvaluation() {
  std::map<std::uint32_t, std::uint32_t> live;
  for (const auto& [id, seen] : actors_) {
    if (seen.state != "stopped" && seen.state != "failed") live[id] = seen.incarnation;
  }
  if (live.empty()) return Status::Ok();  // no actor to evaluate with
  const int total = std::max(1, options_.config.eval_episodes());
  transport::EvalRequest r;
  r.request_id = static_cast<std::uint64_t>(step_) + 1;
  r.min_policy_version = published_version_;
  const int n = static_cast<int>(live.size());
  r.episodes = (total + n - 1) / n;
  r.seed = static_cast<std::uint64_t>(options_.config.seed()) * 7919ull + r.request_id;
  DFC_RETURN_IF_ERROR(eval_requests_->Write(r));
  PendingEval& p = evals_[r.request_id];
  p.step = step_;
  p.policy_version = published_version_;
  p.asked = std::chrono::steady_clock::now();
  p.awaiting = std::move(live);
  return Status::Ok();
}

Status LearnerProcess::CollectEvalResults(bool final_wait) {
  const auto deadline =
      std::chrono::steady_clock::now() +
      std::chrono::duration_cast<std::chrono::steady_clock::duration>(
          std::chrono::duration<double>(final_wait ? options_.eval_timeout_s : 0.0));
  do {
    std::vector<transport::EvalResult> results;
    eval_results_->Take(results, 64);
    for (const auto& r : results) {
      auto it = evals_.find(r.request_id);
      if (it == evals_.end()) continue;
      PendingEval& p = it->second;
      ++p.reported;
      p.awaiting.erase(r.actor_id);
      p.episodes += r.episodes;
      p.successes += r.successes;
      p.return_sum += r.return_sum;
      p.return_sq_sum += r.return_sq_sum;
      p.length_sum += r.length_sum;
    }
    // In request (step) order, stopping at the first still waiting: a later evaluation that
    // completes first (its actors answered while an earlier one waits on a restarted or slow
    // actor) is logged after it, so eval.csv's steps stay in order.
    for (auto it = evals_.begin(); it != evals_.end();) {
      PendingEval& p = it->second;
      const bool complete = p.awaiting.empty();
      if (!complete && Since(p.asked) < options_.eval_timeout_s) break;
      if (p.episodes > 0) {
        const double n = p.episodes;
        const double rate = p.successes / n;
        const double mean = p.return_sum / n;
        const double var = std::max(0.0, p.return_sq_sum / n - mean * mean);
        DFC_RETURN_IF_ERROR(
            eval_log_->Log(p.step, {{"success", 100.0 * rate},
                                    {"success_std", 100.0 * std::sqrt(rate * (1 - rate))},
                                    {"return_mean", mean},
                                    {"return_std", std::sqrt(var)},
                                    {"length_mean", p.length_sum / n},
                                    {"episodes", n},
                                    {"actors", static_cast<double>(p.reported)},
                                    {"policy_version", static_cast<double>(p.policy_version)},
                                    {"online", p.step > options_.offline_steps ? 1.0 : 0.0}}));
        if (options_.progress) {
          std::fprintf(stderr, "\neval step %lld (%s): success %.1f%%, return %.1f, %d episodes\n",
                       static_cast<long long>(p.step),
                       p.step > options_.offline_steps ? "online" : "offline", 100.0 * rate, mean,
                       p.episodes);
        }
      }
      it = evals_.erase(it);
    }
    if (!final_wait || evals_.empty()) break;
    ReadStatusAndControl();
    PublishStatus("evaluating");
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  } while (std::chrono::steady_clock::now() < deadline);
  return Status::Ok();
}

Status LearnerProcess::Checkpoint() {
  return checkpoint::WriteCheckpoint(MakeCheckpoint(*agent_, sampler_rng_, config_text_, step_),
                                     options_.out);
}

void LearnerProcess::PublishStatus(const std::string& state) {
  const double dt = Since(window_start_);
  if (dt > 0.2) {
    steps_per_s_ = static_cast<double>(step_ - window_steps_) / dt;
    window_steps_ = step_;
    window_start_ = std::chrono::steady_clock::now();
  }
  transport::ProcessStatus s;
  s.role = "learner";
  s.id = options_.id;
  s.host = options_.host;
  s.pid = options_.pid;
  s.state = state;
  s.steps = step_;
  s.policy_version = published_version_;
  s.time_s = Since(start_);
  const bool collect = online() && step_ < total_steps_ && state != "stopped";
  s.metrics = {{"collect", collect ? 1.0 : 0.0},
               {"online", online() ? 1.0 : 0.0},
               {"total_steps", static_cast<double>(total_steps_)},
               {"steps_per_s", steps_per_s_},
               {"wait_s", wait_s_},
               {"batches_rejected", static_cast<double>(batches_rejected_)},
               {"batches_skipped", static_cast<double>(batches_skipped_)},
               {"actors", static_cast<double>(actors_.size())}};
  for (const auto& [name, value] : metrics_) {
    if (s.metrics.size() >= 24) break;
    s.metrics.emplace_back(name, value);
  }
  s.last_error = last_error_;
  last_status_ = std::chrono::steady_clock::now();
  static_cast<void>(status_out_->Write(s));  // best effort: the next status replaces it
}

Status LearnerProcess::Run(const std::atomic<bool>& stop) {
  DFC_RETURN_IF_ERROR(Publish());
  PublishStatus("running");
  std::vector<std::pair<std::string, double>> row;
  std::int64_t log_window_start = step_;
  auto log_window = std::chrono::steady_clock::now();
  while (step_ < total_steps_) {
    ReadStatusAndControl();
    if (stop.load(std::memory_order_relaxed) || stop_requested_) break;
    DFC_RETURN_IF_ERROR(RequestCredits());
    StatusOr<bool> got = NextBatch(stop);
    if (!got.ok()) return got.status();
    if (!*got) break;
    if (Status s = agent_->TrainStep(batch_, metrics_); !s.ok()) {
      PublishStatus("failed");
      return Status::Error("step " + std::to_string(step_ + 1) + ": " + s.message() +
                           ". Stopped; the last good checkpoint is in " + options_.out +
                           "/checkpoints");
    }
    ++step_;
    const RunConfig& c = options_.config;
    if ((c.log_every() > 0 && step_ % c.log_every() == 0) || step_ == total_steps_) {
      row.clear();
      for (const auto& [name, value] : metrics_) row.emplace_back(name, value);
      row.emplace_back("steps_per_s",
                       (step_ - log_window_start) / std::max(1e-9, Since(log_window)));
      row.emplace_back("online", online() ? 1.0 : 0.0);
      log_window_start = step_;
      log_window = std::chrono::steady_clock::now();
      DFC_RETURN_IF_ERROR(metrics_log_->Log(step_, row));
    }
    const bool eval_now = (c.eval_every() > 0 && step_ % c.eval_every() == 0) ||
                          step_ == options_.offline_steps || step_ == total_steps_;
    if (step_ % options_.publish_every == 0 || eval_now) DFC_RETURN_IF_ERROR(Publish());
    if (eval_now) DFC_RETURN_IF_ERROR(RequestEvaluation());
    if (c.checkpoint_every() > 0 && step_ % c.checkpoint_every() == 0) {
      DFC_RETURN_IF_ERROR(Checkpoint());
    }
    DFC_RETURN_IF_ERROR(CollectEvalResults(false));
    if (Since(last_status_) >= options_.status_every_s) PublishStatus(state_);
  }
  DFC_RETURN_IF_ERROR(Checkpoint());
  DFC_RETURN_IF_ERROR(Publish());
  PublishStatus("evaluating");
  DFC_RETURN_IF_ERROR(CollectEvalResults(true));
  PublishStatus("stopped");
  return Status::Ok();
}

}  // namespace dfc::learner
