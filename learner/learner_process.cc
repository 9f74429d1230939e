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
#include "common/clock.h"
#include "common/nn/isa.h"
#include "common/nn/matmul_precision.h"
#include "learner/agent_options.h"
#include "learner/o2o.h"
#include "learner/policy_export.h"
#include "learner/trainer/eval_columns.h"
#include "learner/trainer/run_seeds.h"

namespace dfc::learner {
namespace {

std::int64_t ReadVersionFile(const std::string& path) {
  std::ifstream in(path);
  std::int64_t v = 0;
  if (in >> v) return v;
  return 0;
}

}  // namespace

LearnerProcess::LearnerProcess(LearnerProcessOptions options)
    : options_(std::move(options)),
      total_steps_(options_.offline_steps + options_.online_steps),
      evals_(options_.eval_timeout_s),
      start_(std::chrono::steady_clock::now()),
      last_status_(start_),
      window_start_(start_) {}

StatusOr<std::unique_ptr<LearnerProcess>> LearnerProcess::Make(LearnerProcessOptions options,
                                                               transport::Bus& bus) {
  namespace fs = std::filesystem;
  if (options.obs_dim <= 0 || options.action_dim <= 0) {
    return Status::Error("learner: obs_dim and action_dim must be positive");
  }
  // The defaults resolved: config.txt and the checkpoints record the values this run uses, and
  // the weights carry its exploration noise to every actor.
  options.config = ResolvedRunConfig(options.config, O2oPlan{.offline_steps = options.offline_steps,
                                                             .online_steps = options.online_steps});
  std::unique_ptr<LearnerProcess> l(new LearnerProcess(std::move(options)));
  const LearnerProcessOptions& o = l->options_;
  DFC_ASSIGN_OR_RETURN(l->run_, TrainingRun::Make({.config = o.config,
                                                   .obs_dim = o.obs_dim,
                                                   .action_dim = o.action_dim,
                                                   .out = o.out,
                                                   .resume = o.resume,
                                                   .init_from = o.init_from,
                                                   .sampler_seed = kRemoteSamplerSeed}));
  std::fprintf(stderr, "learner: matmul %s\n",
               nn::DescribePrecision(l->run_->agent().options().matmul_precision).c_str());
  for (const std::string& notice : l->run_->notices()) {
    std::fprintf(stderr, "learner: %s\n", notice.c_str());
  }

  DFC_ASSIGN_OR_RETURN(l->weights_, bus.MakePublisher<transport::PolicyWeights>());
  DFC_ASSIGN_OR_RETURN(l->status_out_, bus.MakePublisher<transport::ProcessStatus>());
  DFC_ASSIGN_OR_RETURN(l->status_in_, bus.MakeSubscriber<transport::ProcessStatus>());
  DFC_ASSIGN_OR_RETURN(l->control_, bus.MakeSubscriber<transport::Control>());
  DFC_ASSIGN_OR_RETURN(l->eval_requests_, bus.MakePublisher<transport::EvalRequest>());
  DFC_ASSIGN_OR_RETURN(l->eval_results_, bus.MakeSubscriber<transport::EvalResult>());
  LearnerProcess* self = l.get();
  DFC_ASSIGN_OR_RETURN(
      l->source_, CreditedBatchSource::Make(
                      {.learner_id = o.id,
                       .prefetch = o.prefetch,
                       .batch_size = l->run_->agent().options().batch_size,
                       .obs_dim = o.obs_dim,
                       .action_dim = o.action_dim,
                       .online = [self] { return self->online(); },
                       .stopped = [self] { return self->stop_ && self->stopping(*self->stop_); },
                       .while_waiting = [self]() -> Status {
                         self->ReadStatusAndControl();
                         DFC_RETURN_IF_ERROR(self->CollectEvalResults(false));
                         if (SecondsSince(self->last_status_) >= self->options_.status_every_s) {
                           self->PublishStatus(self->source_->state());
                         }
                         return Status::Ok();
                       }},
                      bus));

  l->published_version_ = ReadVersionFile((fs::path(o.out) / "published_version").string());
  // The run's phases, for reports and plots (the offline -> online switch).
  DFC_RETURN_IF_ERROR(
      WriteFileAtomically((fs::path(o.out) / "phases.json").string(),
                          "{\"offline_steps\": " + std::to_string(o.offline_steps) +
                              ", \"online_steps\": " + std::to_string(o.online_steps) + "}\n"));
  DFC_ASSIGN_OR_RETURN(l->eval_log_, l->run_->OpenEvalLog());

  TrainerHooks hooks;
  hooks.stop = [self] {
    self->ReadStatusAndControl();
    return self->stop_ && self->stopping(*self->stop_);
  };
  hooks.log_columns = [self](std::int64_t, MetricsRow& row) {
    row.emplace_back("online", self->online() ? 1.0 : 0.0);
  };
  hooks.after_step = [self](std::int64_t step, const MetricsRow&) { return self->AfterStep(step); };
  l->trainer_ = l->run_->MakeTrainer(*l->source_, l->total_steps_, std::move(hooks));
  l->PublishStatus("starting");
  return l;
}

Status LearnerProcess::Publish() {
  DFC_ASSIGN_OR_RETURN(ExportedPolicy exported, ExportPolicy(agent()));
  const std::span<const float> weights = exported.weights;
  const AgentOptions& a = agent().options();
  transport::PolicyWeights& w = outgoing_;
  w.kind = exported.kind;
  // Strictly increasing, also after a restart from a checkpoint older than what was published.
  w.version = std::max(step(), published_version_ + 1);
  w.obs_dim = a.obs_dim;
  w.action_dim = a.action_dim;
  w.hidden = a.hidden;
  w.layer_norm = a.actor_layer_norm;
  // The run's noise travels with the policy, so that an actor started anywhere, at any time,
  // explores as this run's agent does (transient-local: late joiners get it too).
  w.exploration_noise = ExplorationNoise(options_.config.agent());
  // So does the precision of acting, with what this learner runs, for the actors' warning.
  w.matmul_precision = static_cast<std::uint32_t>(a.matmul_precision);
  w.learner_precision = nn::DescribePrecision(a.matmul_precision);
  w.weights.assign(weights.begin(), weights.end());
  transport::Seal(w);
  DFC_RETURN_IF_ERROR(weights_->Write(w));
  published_version_ = w.version;
  return WriteFileAtomically((std::filesystem::path(options_.out) / "published_version").string(),
                             std::to_string(published_version_) + "\n");
}

void LearnerProcess::ReadStatusAndControl() {
  statuses_in_.clear();
  status_in_->Take(statuses_in_, 256);
  for (const auto& s : statuses_in_) {
    if (s.role != "actor") continue;
    actors_[s.id] = {s.state, s.incarnation, std::chrono::steady_clock::now()};
    evals_.ActorStatus(s.id, s.incarnation, s.state == "stopped" || s.state == "failed");
  }
  std::vector<transport::Control> controls;
  control_->Take(controls, 16);
  for (const auto& c : controls) {
    if (c.generation <= control_generation_) continue;
    control_generation_ = c.generation;
    if (c.command == transport::Command::kStop) stop_requested_ = true;
    if (c.command == transport::Command::kCheckpoint) {
      if (Status s = trainer_->Checkpoint(); !s.ok()) last_error_ = s.message();
    }
  }
}

void LearnerProcess::ForgetSilentActors() {
  for (auto& [id, seen] : actors_) {
    if (seen.state == "stopped" || seen.state == "failed" || seen.state == "silent") continue;
    if (SecondsSince(seen.heard) < options_.actor_silence_s) continue;
    seen.state = "silent";
    evals_.ActorStatus(id, seen.incarnation, /*gone=*/true);
  }
}

Status LearnerProcess::RequestEvaluation() {
  ForgetSilentActors();
  std::map<std::uint32_t, std::uint32_t> live;
  for (const auto& [id, seen] : actors_) {
    if (seen.state != "stopped" && seen.state != "failed" && seen.state != "silent") {
      live[id] = seen.incarnation;
    }
  }
  if (live.empty()) return Status::Ok();  // no actor to evaluate with
  const int total = std::max(1, options_.config.eval_episodes());
  transport::EvalRequest r;
  r.request_id = static_cast<std::uint64_t>(step()) + 1;
  r.min_policy_version = published_version_;
  const int n = static_cast<int>(live.size());
  r.episodes = (total + n - 1) / n;
  r.seed = EvalRequestSeed(options_.config.seed(), r.request_id);
  DFC_RETURN_IF_ERROR(eval_requests_->Write(r));
  evals_.Ask(r.request_id, step(), published_version_, std::move(live),
             std::chrono::steady_clock::now());
  return Status::Ok();
}

Status LearnerProcess::CollectEvalResults(bool final_wait) {
  const auto deadline =
      std::chrono::steady_clock::now() +
      std::chrono::duration_cast<std::chrono::steady_clock::duration>(
          std::chrono::duration<double>(final_wait ? options_.eval_timeout_s : 0.0));
  do {
    ForgetSilentActors();
    results_in_.clear();
    eval_results_->Take(results_in_, 64);
    for (const auto& r : results_in_) evals_.Add(r);
    for (const EvalSummaryRow& e : evals_.TakeDone(std::chrono::steady_clock::now())) {
      const bool online_eval = e.step > options_.offline_steps;
      MetricsRow row = EvalRow({.success = e.success,
                                .success_std = e.success_std,
                                .return_mean = e.return_mean,
                                .return_std = e.return_std,
                                .length_mean = e.length_mean,
                                .episodes = e.episodes});
      row.emplace_back("actors", static_cast<double>(e.actors));
      row.emplace_back("policy_version", static_cast<double>(e.policy_version));
      row.emplace_back("online", online_eval ? 1.0 : 0.0);
      DFC_RETURN_IF_ERROR(eval_log_->Log(e.step, row));
      if (options_.progress) {
        // The actors evaluate in the precision the weights carry (the run's): said with it.
        std::fprintf(stderr,
                     "\neval step %lld (%s): success %.1f%%, return %.1f, %d episodes (actors "
                     "acting in agent.matmul_precision %s)\n",
                     static_cast<long long>(e.step), online_eval ? "online" : "offline", e.success,
                     e.return_mean, e.episodes,
                     nn::MatmulPrecisionName(agent().options().matmul_precision));
      }
    }
    if (!final_wait || evals_.empty()) break;
    ReadStatusAndControl();
    PublishStatus("evaluating");
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  } while (std::chrono::steady_clock::now() < deadline);
  return Status::Ok();
}

void LearnerProcess::PublishStatus(const std::string& state) {
  const std::int64_t at = step();
  const double dt = SecondsSince(window_start_);
  if (dt > 0.2) {
    steps_per_s_ = static_cast<double>(at - window_steps_) / dt;
    window_steps_ = at;
    window_start_ = std::chrono::steady_clock::now();
  }
  if (source_->rejected() != rejected_seen_) {
    rejected_seen_ = source_->rejected();
    last_error_ = source_->last_rejection();
  }
  transport::ProcessStatus s;
  s.role = "learner";
  s.id = options_.id;
  s.host = options_.host;
  s.pid = options_.pid;
  s.state = state;
  s.steps = at;
  s.policy_version = published_version_;
  s.time_s = SecondsSince(start_);
  const bool collect = online() && at < total_steps_ && state != "stopped";
  s.metrics = {{"collect", collect ? 1.0 : 0.0},
               {"online", online() ? 1.0 : 0.0},
               {"total_steps", static_cast<double>(total_steps_)},
               {"steps_per_s", steps_per_s_},
               {"wait_s", source_->wait_seconds()},
               {"batches_rejected", static_cast<double>(source_->rejected())},
               {"batches_skipped", static_cast<double>(source_->skipped())},
               {"actors", static_cast<double>(actors_.size())},
               // What the gradient-free products run (dfc monitor shows "set / precision").
               {"bf16", nn::EffectivePrecision(agent().options().matmul_precision) ==
                                nn::MatmulPrecision::kBf16Inference
                            ? 1.0
                            : 0.0},
               {"kernel_set", static_cast<double>(nn::ActiveIsa())}};
  for (const auto& [name, value] : trainer_->metrics()) {
    if (s.metrics.size() >= 26) break;  // 16 of the step's, as before the two matmul metrics
    s.metrics.emplace_back(name, value);
  }
  s.last_error = last_error_;
  last_status_ = std::chrono::steady_clock::now();
  static_cast<void>(status_out_->Write(s));  // best effort: the next status replaces it
}

Status LearnerProcess::AfterStep(std::int64_t step) {
  const RunConfig& c = options_.config;
  const bool eval_now = (c.eval_every() > 0 && step % c.eval_every() == 0) ||
                        step == options_.offline_steps || step == total_steps_;
  if (step % options_.publish_every == 0 || eval_now) DFC_RETURN_IF_ERROR(Publish());
  if (eval_now) DFC_RETURN_IF_ERROR(RequestEvaluation());
  DFC_RETURN_IF_ERROR(CollectEvalResults(false));
  if (SecondsSince(last_status_) >= options_.status_every_s) PublishStatus(source_->state());
  return Status::Ok();
}

Status LearnerProcess::Run(const std::atomic<bool>& stop) {
  stop_ = &stop;
  DFC_RETURN_IF_ERROR(Publish());
  PublishStatus("running");
  if (Status s = trainer_->Run(); !s.ok()) {
    last_error_ = s.message();
    PublishStatus("failed");
    return s;
  }
  DFC_RETURN_IF_ERROR(Publish());
  PublishStatus("evaluating");
  DFC_RETURN_IF_ERROR(CollectEvalResults(true));
  PublishStatus("stopped");
  if (options_.progress) {
    std::fprintf(stderr, "learner: done at step %lld; results in %s\n",
                 static_cast<long long>(step()), options_.out.c_str());
  }
  return Status::Ok();
}

}  // namespace dfc::learner
