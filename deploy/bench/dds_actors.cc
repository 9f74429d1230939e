// The actors case: env steps/s of N `dfc actor` processes collecting into this process, against
// one thread stepping env + policy without DDS (bench_dds.h).
#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <thread>
#include <vector>

#include "actor/envs/registry.h"
#include "actor/one_step_policy.h"
#include "common/perf/stats.h"
#include "common/rng.h"
#include "deploy/bench/dds_cases.h"
#include "deploy/cli/command.h"
#include "deploy/cli/dds_flags.h"
#include "deploy/launcher/stop_signal.h"
#include "learner/agent_options.h"

namespace dfc::deploy::bench_dds {
namespace {

// One thread stepping the task with the one-step policy and the actors' exploration noise: what
// an actor would do without DDS, batching or the other processes.
StatusOr<double> BareLoopStepsPerS(const Options& o, const std::vector<int>& hidden,
                                   bool layer_norm, const std::vector<float>& weights) {
  omp_set_num_threads(1);
  DFC_ASSIGN_OR_RETURN(auto env, actor::MakeEnv(o.env));
  const actor::EnvSpec& spec = env->spec();
  actor::OneStepPolicy policy(spec.obs_dim, spec.action_dim,
                              nn::MlpSpec{.input_dim = spec.obs_dim + spec.action_dim,
                                          .hidden = hidden,
                                          .output_dim = spec.action_dim,
                                          .layer_norm = layer_norm});
  DFC_RETURN_IF_ERROR(policy.SetWeights(weights.data(), weights.size()));
  std::vector<float> obs(spec.obs_dim), action(spec.action_dim);
  Rng rng(5);
  std::uint64_t seed = 0;
  env->Reset(seed++, obs.data());
  long steps = 0;
  perf::Stopwatch sw;
  while (sw.Seconds() < o.actor_seconds) {
    for (int k = 0; k < 64; ++k, ++steps) {
      policy.Act(obs.data(), action.data(), rng);
      for (float& a : action) {
        a = std::clamp(static_cast<float>(a + kActorNoise * rng.Normal()), -1.0f, 1.0f);
      }
      const actor::StepResult r = env->Step(action.data(), obs.data());
      if (r.terminated || r.truncated) env->Reset(seed++, obs.data());
    }
  }
  return static_cast<double>(steps) / sw.Seconds();
}

// `n` actor processes collecting: this process plays the learner (weights, then a status with
// collect = 1 every 0.2 s) and the replay (a subscriber draining the transitions, and a replay
// status that admits and announces no insert budget, so none holds them back; an actor collects
// only once it has heard a replay). Transitions received per second over
// o.actor_seconds, once every actor has delivered a batch.
StatusOr<nlohmann::json> ActorsRun(const Options& o, int n, const transport::PolicyWeights& w) {
  DFC_ASSIGN_OR_RETURN(auto scratch, ScratchDir::Make());
  const std::string logs = scratch->path() + "/logs";
  std::filesystem::create_directories(logs);
  const DdsFlags dds = RoleDds(o, "actors" + std::to_string(n));
  DFC_ASSIGN_OR_RETURN(auto bus, MakeBus(dds, "bench"));
  DFC_ASSIGN_OR_RETURN(auto weights, bus->MakePublisher<transport::PolicyWeights>());
  DFC_ASSIGN_OR_RETURN(auto status, bus->MakePublisher<transport::ProcessStatus>());
  DFC_ASSIGN_OR_RETURN(auto transitions, bus->MakeSubscriber<transport::TransitionBatch>());
  // Transient-local: actors that join later still get it.
  DFC_RETURN_IF_ERROR(weights->Write(w));
  transport::ProcessStatus learner_status;
  learner_status.role = "learner";
  learner_status.state = "running";
  learner_status.pid = getpid();
  learner_status.policy_version = w.version;
  learner_status.metrics = {{"collect", 1.0}, {"online", 1.0}};
  transport::ProcessStatus replay_status;
  replay_status.role = "replay";
  replay_status.state = "running";
  replay_status.pid = getpid();
  replay_status.metrics = {{"can_insert", 1.0}};

  Supervisor sup(SelfExe(), logs);
  for (int i = 0; i < n; ++i) {
    DFC_RETURN_IF_ERROR(sup.Start(Child(
        "actor-" + std::to_string(i),
        {"actor", "--env", o.env, "--id", std::to_string(i), "--seed", std::to_string(i + 1),
         "--noise", std::to_string(kActorNoise), "--batch-rows", std::to_string(kActorBatchRows)},
        dds)));
  }
  std::map<std::uint32_t, long> rows;  // per actor, in the measured window
  std::vector<transport::TransitionBatch> got;
  auto last_status = std::chrono::steady_clock::time_point{};
  auto window_start = std::chrono::steady_clock::time_point{};
  bool measuring = false;
  const auto start = std::chrono::steady_clock::now();
  for (;;) {
    const auto now = std::chrono::steady_clock::now();
    if (InstallStopSignals().load()) return Status::Error("interrupted");
    if (now - last_status > std::chrono::milliseconds(200)) {
      learner_status.time_s = Seconds(now - start);
      static_cast<void>(status->Write(learner_status));  // the next one replaces a lost one
      static_cast<void>(status->Write(replay_status));
      last_status = now;
      const std::string dead = DeadChild(sup, logs);
      if (!dead.empty()) return Status::Error(dead);
    }
    if (measuring && Seconds(now - window_start) >= o.actor_seconds) break;
    if (!measuring && static_cast<int>(rows.size()) == n) {
      // Every actor is collecting: count from here.
      measuring = true;
      rows.clear();
      window_start = now;
    }
    if (!measuring && Seconds(now - start) > 60) {
      return Status::Error("only " + std::to_string(rows.size()) + " of " + std::to_string(n) +
                           " actors delivered transitions within 60 s; logs in " + logs);
    }
    transitions->Wait(std::chrono::milliseconds(5));
    got.clear();
    transitions->Take(got, 1024);
    for (const auto& b : got) rows[b.actor_id] += b.rows;
  }
  const double seconds = Seconds(std::chrono::steady_clock::now() - window_start);
  sup.Stop(10.0);
  long total = 0, slowest = std::numeric_limits<long>::max();
  for (const auto& [id, r] : rows) {
    total += r;
    slowest = std::min(slowest, r);
  }
  if (static_cast<int>(rows.size()) < n) slowest = 0;  // one fell silent in the window
  return nlohmann::json{{"case", "actors"},
                        {"env", o.env},
                        {"actors", n},
                        {"policy_hidden", w.hidden},
                        {"batch_rows", kActorBatchRows},
                        {"seconds", seconds},
                        {"transitions", total},
                        {"aggregate_steps_per_s", static_cast<double>(total) / seconds},
                        {"per_actor_steps_per_s", static_cast<double>(total) / seconds / n},
                        {"slowest_actor_steps_per_s", static_cast<double>(slowest) / seconds}};
}

}  // namespace

StatusOr<std::vector<nlohmann::json>> ActorsCase(const Options& o) {
  DFC_ASSIGN_OR_RETURN(auto config, BenchConfig(o));
  DFC_ASSIGN_OR_RETURN(auto env, actor::MakeEnv(o.env));
  const actor::EnvSpec& spec = env->spec();
  // The policy the learner case's config would publish for this task.
  const learner::AgentOptions agent =
      learner::AgentOptionsFromConfig(config, spec.obs_dim, spec.action_dim);
  transport::PolicyWeights w;
  w.version = 1;
  w.obs_dim = spec.obs_dim;
  w.action_dim = spec.action_dim;
  w.hidden = agent.hidden;
  w.layer_norm = agent.actor_layer_norm;
  {
    const actor::OneStepPolicy shape(spec.obs_dim, spec.action_dim,
                                     nn::MlpSpec{.input_dim = spec.obs_dim + spec.action_dim,
                                                 .hidden = w.hidden,
                                                 .output_dim = spec.action_dim,
                                                 .layer_norm = w.layer_norm});
    w.weights.resize(shape.weight_count());
  }
  Rng init(3);
  for (float& v : w.weights) v = static_cast<float>(init.Uniform(-0.05, 0.05));
  transport::Seal(w);
  // The bare loop before and after the actor runs, the faster one kept: load from elsewhere
  // only ever slows it, and one slow reading would flatter every ratio.
  DFC_ASSIGN_OR_RETURN(auto before, BareLoopStepsPerS(o, w.hidden, w.layer_norm, w.weights));
  std::vector<nlohmann::json> lines;
  for (int n : o.actor_counts) {
    DFC_ASSIGN_OR_RETURN(auto r, ActorsRun(o, n, w));
    lines.push_back(std::move(r));
  }
  DFC_ASSIGN_OR_RETURN(auto after, BareLoopStepsPerS(o, w.hidden, w.layer_norm, w.weights));
  const double bare = std::max(before, after);
  for (nlohmann::json& r : lines) {
    r["bare_loop_steps_per_s"] = bare;
    r["aggregate_vs_bare_loop"] = r["aggregate_steps_per_s"].get<double>() / bare;
    r["per_actor_vs_bare_loop"] = r["per_actor_steps_per_s"].get<double>() / bare;
    r["cores"] = std::thread::hardware_concurrency();
    r["omp_wait_policy"] = "passive";  // Supervisor sets it for its children
    r["transport"] = "dfc actor processes -> this process over loopback UDP";
  }
  return lines;
}

}  // namespace dfc::deploy::bench_dds
