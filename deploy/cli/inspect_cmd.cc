#include "deploy/cli/inspect_cmd.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "actor/envs/registry.h"
#include "actor/reset_rollouts.h"
#include "actor/return_truth.h"
#include "common/cpu_cores.h"
#include "deploy/cli/command.h"
#include "deploy/cli/return_figure.h"
#include "learner/agent_checkpoint.h"
#include "learner/trainer/acting_policy.h"

namespace dfc::deploy {
namespace {

struct Options {
  std::string checkpoint;
  std::vector<float> obs;
  std::vector<std::string> action_text;  // numbers, or the one word "policy"
  std::vector<float> action;             // resolved from action_text in Run
  bool policy_action = false;            // --action policy
  std::uint64_t action_seed = 0;         // the noise of the policy's first action
  CLI::Option* start_seed_option = nullptr;
  std::uint64_t start_seed = 0;  // with start_seed_option->count(): the state is Reset(start_seed)
  int threads = 0;               // rollout threads; 0: the usable cores
  bool json = false;
  int calls = 1;     // critic calls pooled (each M fresh samples)
  int rollouts = 0;  // > 0: Monte Carlo truth from the env
  std::uint64_t seed = 0;
  double kappa = -1;       // < 0: the checkpoint's huber_kappa
  std::string truth_file;  // return samples to compare with, instead of rollouts
  std::string plot;        // CDF figure (.png / .svg / .pdf)
};

bool HasStartSeed(const Options& o) {
  return o.start_seed_option != nullptr && o.start_seed_option->count() > 0;
}

// --action: numbers, or the one word "policy" (the checkpoint's one-step policy picks it).
Status ParseAction(Options& o) {
  if (o.action_text.size() == 1 && o.action_text[0] == "policy") {
    o.policy_action = true;
    return Status::Ok();
  }
  o.action.clear();
  for (const std::string& token : o.action_text) {
    char* end = nullptr;
    const float v = std::strtof(token.c_str(), &end);
    if (token.empty() || *end != '\0' || !std::isfinite(v)) {
      return Status::Error("--action: '" + token +
                           "' is not a finite number; give the action's values comma separated "
                           "(e.g. --action 0.1,0.2), or --action policy for the checkpoint's own");
    }
    o.action.push_back(v);
  }
  return Status::Ok();
}

// With --start-seed S the decision state is the env's Reset(S) (a pure function of the seed):
// its observation replaces --obs, which, if given too, must agree with it.
Status ResetObservation(Options& o, const learner::LoadedAgent& loaded) {
  const std::string& env_name = loaded.config.env();
  if (env_name.empty()) {
    return Status::Error(
        "--start-seed: the checkpoint's config names no env to reset; give the state with --obs "
        "(and --truth FILE for the truth) instead");
  }
  DFC_ASSIGN_OR_RETURN_CTX(auto env, actor::MakeEnv(env_name),
                           "--start-seed needs a checkpoint whose env dfc simulates (`dfc tasks` "
                           "lists them); give the state with --obs and --truth FILE instead");
  const int obs_dim = env->spec().obs_dim;
  if (obs_dim != loaded.agent->options().obs_dim) {
    return Status::Error("--start-seed: " + env_name + " has observations of " +
                         std::to_string(obs_dim) + " values, the checkpoint's agent takes " +
                         std::to_string(loaded.agent->options().obs_dim));
  }
  std::vector<float> reset(obs_dim);
  env->Reset(o.start_seed, reset.data());
  if (!o.obs.empty()) {
    if (static_cast<int>(o.obs.size()) != obs_dim) {
      return Status::Error("--obs has " + std::to_string(o.obs.size()) + " values, but " +
                           env_name + "'s reset observation has " + std::to_string(obs_dim) +
                           "; drop --obs (--start-seed gives the state)");
    }
    for (int i = 0; i < obs_dim; ++i) {
      // Float tolerance: the values a user copies from a printout of the reset.
      if (std::abs(o.obs[i] - reset[i]) > 1e-4f * (1.0f + std::abs(reset[i]))) {
        return Status::Error(
            "--obs[" + std::to_string(i) + "] = " + std::to_string(o.obs[i]) + " but " + env_name +
            "'s reset with seed " + std::to_string(o.start_seed) + " observes " +
            std::to_string(reset[i]) + "; drop --obs (--start-seed gives the state) or fix it");
      }
    }
  }
  o.obs = std::move(reset);
  return Status::Ok();
}

// --action policy: the checkpoint's exploring one-step policy at the state, its noise from
// Rng(--action-seed), so the same command picks the same action.
Status PolicyAction(Options& o, learner::Agent& agent) {
  DFC_ASSIGN_OR_RETURN(auto policy, learner::MakeActingPolicy(agent));
  o.action.assign(agent.options().action_dim, 0.0f);
  Rng rng(o.action_seed);
  policy->Act(o.obs.data(), o.action.data(), rng);
  return Status::Ok();
}

std::string Values(const std::vector<float>& v) {
  std::string s = "(";
  char buffer[32];
  for (std::size_t i = 0; i < v.size(); ++i) {
    std::snprintf(buffer, sizeof(buffer), "%s%.4g", i == 0 ? "" : ", ", v[i]);
    s += buffer;
  }
  return s + ")";
}

nlohmann::json Summary(const std::vector<float>& sorted) {
  double mean = 0, sq = 0;
  for (float z : sorted) mean += z / static_cast<double>(sorted.size());
  for (float z : sorted) sq += (z - mean) * (z - mean) / static_cast<double>(sorted.size());
  return {{"quantiles", sorted}, {"mean", mean}, {"std", std::sqrt(sq)}};
}

std::vector<double> ToDouble(const std::vector<float>& v) { return {v.begin(), v.end()}; }

// The figure: every distribution as its CDF (return_figure.h), the truth's beside the critics'.
Status SaveReturnFigure(const Options& o, const learner::ReturnDistribution& d,
                        const std::vector<double>& truth, const std::vector<double>& huber,
                        double kappa) {
  char title[200];
  if (HasStartSeed(o)) {
    // A manipulation state is dozens of values: name it by its reset seed instead.
    std::snprintf(title, sizeof(title), "return distribution at the reset of seed %llu, a = %s",
                  static_cast<unsigned long long>(o.start_seed),
                  o.policy_action ? "the policy's" : "given");
  } else {
    std::snprintf(title, sizeof(title), "return distribution at s = (%.2f, %.2f), a = (%.2f, %.2f)",
                  o.obs[0], o.obs.size() > 1 ? o.obs[1] : 0.0f, o.action[0],
                  o.action.size() > 1 ? o.action[1] : 0.0f);
  }
  char huber_label[80];
  std::snprintf(huber_label, sizeof(huber_label), "Huber quantiles of the truth (kappa %g)", kappa);
  const std::string source = o.truth_file.empty() ? " rollouts" : " samples";
  return ReturnCdfFigure({.title = title,
                          .x_label = "discounted return",
                          .main = ToDouble(d.main),
                          .flow = ToDouble(d.flow),
                          .truth = truth,
                          .truth_label = "truth (" + std::to_string(truth.size()) + source + ")",
                          .huber = huber,
                          .huber_label = huber_label})
      .Save(o.plot);
}

// The truth the critics are read against: Monte Carlo rollouts of the checkpoint's one-step
// policy from (s, a) in its env, or the samples of a file; its Huber quantiles at the main
// critic's kappa; W1 distances.
StatusOr<actor::MonteCarloReturns> TruthSamples(const Options& o, learner::LoadedAgent& loaded) {
  actor::MonteCarloReturns mc;
  if (!o.truth_file.empty()) {
    std::ifstream in(o.truth_file);
    if (!in) return Status::Error("--truth: cannot read " + o.truth_file);
    std::string token;
    while (in >> token) {
      char* end = nullptr;
      const double v = std::strtod(token.c_str(), &end);
      if (end == token.c_str() || *end != '\0' || !std::isfinite(v)) {
        return Status::Error("--truth " + o.truth_file + ": '" + token +
                             "' is not a finite number (the file holds return samples, one per "
                             "line or separated by spaces)");
      }
      mc.returns.push_back(v);
    }
    if (mc.returns.empty()) return Status::Error("--truth " + o.truth_file + " holds no samples");
    std::sort(mc.returns.begin(), mc.returns.end());
    double sum = 0, sq = 0;
    for (double g : mc.returns) sum += g;
    mc.mean = sum / mc.returns.size();
    for (double g : mc.returns) sq += (g - mc.mean) * (g - mc.mean);
    mc.std = std::sqrt(sq / mc.returns.size());
    return mc;
  }
  const std::string& env_name = loaded.config.env();
  if (env_name.empty()) {
    return Status::Error(
        "--rollouts: the checkpoint's config names no env to roll out in; give "
        "--truth FILE with return samples instead");
  }
  learner::Agent& agent = *loaded.agent;
  if (HasStartSeed(o)) {
    // Any simulated env: rollout k is Reset(S), the first action, then the exploring one-step
    // policy with noise seed + k (actor/reset_rollouts.h), one env and policy per thread.
    actor::ResetRolloutOptions r{.start_seed = o.start_seed,
                                 .first_action = o.action,
                                 .gamma = agent.options().discount,
                                 .rollouts = o.rollouts,
                                 .seed = o.seed,
                                 .threads = o.threads > 0 ? o.threads : UsableCores()};
    return actor::RolloutReturnsFromReset(
        [&]() { return actor::MakeEnv(env_name); },
        [&]() -> StatusOr<std::unique_ptr<actor::Policy>> {
          DFC_ASSIGN_OR_RETURN(auto policy, learner::MakeActingPolicy(agent));
          return std::unique_ptr<actor::Policy>(std::move(policy));
        },
        r);
  }
  DFC_ASSIGN_OR_RETURN_CTX(auto env, actor::MakeMazeEnv(env_name),
                           "--rollouts from --obs needs a simulated point maze (its observation "
                           "is the position); give --start-seed S to start from an env reset "
                           "instead, or --truth FILE");
  const learner::AgentOptions& a = agent.options();
  // The exploring policy: the critics estimate the returns of the policy that is sampled.
  DFC_ASSIGN_OR_RETURN(auto policy, learner::MakeActingPolicy(agent));
  return actor::RolloutReturns(*env, *policy, {o.obs[0], o.obs[1]}, o.action, a.discount,
                               o.rollouts, o.seed);
}

Status AddTruth(const Options& o, learner::LoadedAgent& loaded,
                const learner::ReturnDistribution& d, nlohmann::json& out) {
  DFC_ASSIGN_OR_RETURN(auto truth, TruthSamples(o, loaded));
  const actor::MonteCarloReturns& mc = truth;
  const double kappa = o.kappa > 0 ? o.kappa : loaded.agent->options().huber_kappa;
  // The truth's quantiles at the critic's own M midpoints (the levels its outputs are trained at).
  const int m = std::max(1, loaded.agent->options().num_return_samples);
  const std::vector<double> taus = actor::QuantileMidpoints(m);
  std::vector<double> at_taus, huber;
  for (double tau : taus) {
    at_taus.push_back(actor::EmpiricalQuantile(mc.returns, tau));
    huber.push_back(actor::HuberQuantile(mc.returns, tau, kappa));
  }
  out["truth"] = {
      {"source", !o.truth_file.empty() ? o.truth_file
                 : HasStartSeed(o)     ? "rollouts in " + loaded.config.env() +
                                         " from its reset with seed " + std::to_string(o.start_seed)
                                   : "rollouts in " + loaded.config.env()},
      {"quantiles", at_taus},
      {"mean", mc.mean},
      {"std", mc.std},
      {"samples", static_cast<int>(mc.returns.size())},
      {"truncated", mc.truncated}};
  out["huber_quantiles"] = {{"kappa", kappa}, {"quantiles", huber}};
  nlohmann::json w1 = nlohmann::json::object();
  if (!d.main.empty()) {
    w1["main_to_truth"] = actor::Wasserstein1(ToDouble(d.main), mc.returns);
    w1["main_to_huber_quantiles"] = actor::Wasserstein1(ToDouble(d.main), huber);
  }
  if (!d.flow.empty()) w1["flow_to_truth"] = actor::Wasserstein1(ToDouble(d.flow), mc.returns);
  w1["huber_quantiles_to_truth"] = actor::Wasserstein1(huber, mc.returns);
  out["w1"] = w1;
  out["mean_error"] = d.main_mean - mc.mean;
  if (!o.plot.empty()) {
    DFC_RETURN_IF_ERROR(SaveReturnFigure(o, d, mc.returns, huber, kappa));
  }
  return Status::Ok();
}

int Run(const Options& given) {
  Options o = given;  // the state and action resolved below
  if (!o.plot.empty() && o.rollouts == 0 && o.truth_file.empty()) {
    std::cerr << "dfc inspect: --plot draws the critics against the true distribution; give "
                 "--rollouts N (e.g. 1000) or --truth FILE too"
              << std::endl;
    return 2;
  }
  if (Status s = ParseAction(o); !s.ok()) {
    std::cerr << "dfc inspect: " << s.message() << std::endl;
    return 2;
  }
  if (o.obs.empty() && !HasStartSeed(o)) {
    std::cerr << "dfc inspect: give the state: --obs with its values, or --start-seed S for the "
                 "reset of the checkpoint's env with seed S"
              << std::endl;
    return 2;
  }
  DFC_ASSIGN_OR_FAIL(auto loaded, learner::LoadAgent(o.checkpoint), "inspect", 1);
  learner::Agent& agent = *loaded.agent;
  const learner::AgentOptions& opt = agent.options();
  if (HasStartSeed(o)) {
    if (Status s = ResetObservation(o, loaded); !s.ok()) {
      std::cerr << "dfc inspect: " << s.message() << std::endl;
      return 2;
    }
  }
  if (o.policy_action && static_cast<int>(o.obs.size()) == opt.obs_dim) {
    if (Status s = PolicyAction(o, agent); !s.ok()) {
      std::cerr << "dfc inspect: --action policy: " << s.message() << std::endl;
      return 2;
    }
  }
  if (HasStartSeed(o) && static_cast<int>(o.action.size()) != opt.action_dim) {
    std::cerr << "dfc inspect: --action has " << o.action.size() << " values, the checkpoint's "
              << "agent takes actions of " << opt.action_dim << " (or give --action policy)"
              << std::endl;
    return 2;
  }
  if (static_cast<int>(o.obs.size()) != opt.obs_dim ||
      static_cast<int>(o.action.size()) != opt.action_dim) {
    std::cerr << "dfc inspect: the checkpoint's agent takes observations of " << opt.obs_dim
              << " values and actions of " << opt.action_dim << "; given --obs with "
              << o.obs.size() << " and --action with " << o.action.size() << std::endl;
    return 2;
  }
  // Pooled over --calls draws of the critics' noise (each call is M fresh samples).
  learner::ReturnDistribution d = agent.Inspect(o.obs.data(), o.action.data());
  for (int c = 1; c < o.calls; ++c) {
    const learner::ReturnDistribution more = agent.Inspect(o.obs.data(), o.action.data());
    d.main.insert(d.main.end(), more.main.begin(), more.main.end());
    d.flow.insert(d.flow.end(), more.flow.begin(), more.flow.end());
    d.main_mean += (more.main_mean - d.main_mean) / (c + 1);
  }
  std::sort(d.main.begin(), d.main.end());
  std::sort(d.flow.begin(), d.flow.end());
  nlohmann::json out;
  if (d.main.empty()) {
    out["main"] = {{"mean", d.main_mean}};
  } else {
    out["main"] = Summary(d.main);
  }
  if (!d.flow.empty()) out["flow"] = Summary(d.flow);
  // A state or action dfc chose is part of the answer: say which.
  const bool derived = HasStartSeed(o) || o.policy_action;
  if (derived) {
    out["obs"] = o.obs;
    out["action"] = o.action;
    if (HasStartSeed(o)) out["start_seed"] = o.start_seed;
    out["action_source"] =
        o.policy_action ? "policy (noise seed " + std::to_string(o.action_seed) + ")" : "given";
  }
  if (o.rollouts > 0 || !o.truth_file.empty()) {
    if (Status s = AddTruth(o, loaded, d, out); !s.ok()) {
      std::cerr << "dfc inspect: " << s.message() << std::endl;
      return 2;
    }
  }
  if (o.json) {
    std::cout << out.dump() << std::endl;
    return 0;
  }
  std::printf("%s agent, step %lld (%s)\n", agent.name(), static_cast<long long>(loaded.step),
              loaded.path.c_str());
  for (const char* critic : {"main", "flow"}) {
    if (!out.contains(critic)) continue;
    const auto& c = out[critic];
    std::printf("%-5s mean %.4f", critic, c["mean"].get<double>());
    if (c.contains("std")) {
      const auto q = c["quantiles"].get<std::vector<double>>();
      std::printf("  std %.4f  min %.4f  median %.4f  max %.4f  (%zu samples)",
                  c["std"].get<double>(), q.front(), q[q.size() / 2], q.back(), q.size());
    }
    std::printf("\n");
  }
  if (derived) {
    if (HasStartSeed(o)) {
      std::printf("state: %s reset with seed %llu, obs %s\n", loaded.config.env().c_str(),
                  static_cast<unsigned long long>(o.start_seed), Values(o.obs).c_str());
    }
    std::printf("action: %s, %s\n", out["action_source"].get<std::string>().c_str(),
                Values(o.action).c_str());
  }
  if (out.contains("truth")) {
    const auto& mc = out["truth"];
    std::printf("truth mean %.4f  std %.4f  (%d samples: %s; %d cut by the time limit)\n",
                mc["mean"].get<double>(), mc["std"].get<double>(), mc["samples"].get<int>(),
                mc["source"].get<std::string>().c_str(), mc["truncated"].get<int>());
    for (const auto& [name, w1] : out["w1"].items()) {
      std::printf("W1 %-28s %.4f\n", name.c_str(), w1.get<double>());
    }
  }
  if (!o.plot.empty()) std::printf("figure: %s\n", o.plot.c_str());
  return 0;
}

}  // namespace

void AddInspectCommand(CLI::App& app) {
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "inspect",
      "The return distribution at (s, a) from each critic of a checkpoint: sorted "
      "quantiles, mean, std");
  cmd->add_option("--checkpoint", o->checkpoint,
                  "A checkpoint file, or a run directory (its latest checkpoint)")
      ->required();
  cmd->add_option("--obs", o->obs,
                  "Observation values, comma separated (not needed with --start-seed; if given "
                  "there, it must equal the reset's observation)")
      ->delimiter(',');
  o->start_seed_option =
      cmd->add_option("--start-seed", o->start_seed,
                      "The state is the checkpoint's env's reset with this seed (any simulated "
                      "env: manipulation, mazes, ant; a reset is a pure function of its seed); "
                      "its observation is printed (and \"obs\" in --json)");
  cmd->add_option("--action", o->action_text,
                  "Action values, comma separated, or 'policy': the checkpoint's one-step "
                  "policy's action at the state, its noise from --action-seed (printed, and "
                  "\"action\" in --json)")
      ->delimiter(',')
      ->required();
  cmd->add_option("--action-seed", o->action_seed, "Noise seed of --action policy")
      ->capture_default_str();
  cmd->add_flag("--json", o->json,
                R"(One object: {"main": {"quantiles", "mean", "std"}, "flow": {...}}; FQL: )"
                R"({"main": {"mean"}}; with --rollouts / --truth also "truth", "huber_quantiles", )"
                R"("w1", "mean_error"; with --start-seed / --action policy also "obs", "action", )"
                R"("action_source", "start_seed")");
  cmd->add_option("--calls", o->calls,
                  "Pool this many calls of each critic, each with fresh noise (M samples a "
                  "call), for a smoother estimate of its distribution; 1 gives the M samples "
                  "one training target uses")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--rollouts", o->rollouts,
                  "Also measure the true distribution: this many Monte Carlo episodes in the "
                  "run's env, first action --action, then the checkpoint's one-step policy with "
                  "fresh noise each step (rollout k's from seed + k), discounted by its gamma, to "
                  "a success or the episode's end; prints W1 of each critic to it. Each starts "
                  "from the position --obs (point mazes), or with --start-seed S from the env's "
                  "reset S, every rollout the same state: the spread then comes from the "
                  "stochastic policy alone")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--threads", o->threads,
                  "Threads of the --start-seed rollouts, one env each (0: the usable cores); "
                  "the returns do not depend on it")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--truth", o->truth_file,
                  "Compare with these return samples (a text file of numbers) instead of "
                  "rollouts, e.g. a known law or returns measured elsewhere")
      ->check(CLI::ExistingFile);
  cmd->add_option(
         "--seed", o->seed,
         "Seed of the rollouts (rollout k's policy noise, and in a point maze from --obs its "
         "reset, use seed + k)")
      ->capture_default_str();
  cmd->add_option("--kappa", o->kappa,
                  "Huber threshold for the truth's Huber quantiles, the main critic's fixed "
                  "point (default: the checkpoint's huber_kappa)");
  cmd->add_option("--plot", o->plot,
                  "With --rollouts or --truth: draw every distribution as a CDF (.png, .svg or "
                  ".pdf): the truth, its Huber quantiles, the flow and main critics");
  OnRun(cmd, [o] { return Run(*o); });
}

}  // namespace dfc::deploy
