#include "deploy/bench/bench_env.h"

#include <omp.h>

#include <atomic>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "actor/envs/registry.h"
#include "actor/one_step_policy.h"
#include "common/perf/stats.h"
#include "common/rng.h"
#include "deploy/cli/command.h"

namespace dfc::deploy {
namespace {

struct Options {
  std::string env = "pointmaze-medium-navigate-singletask-task1-v0";
  double seconds = 1.0;
  bool json = false;
};

enum class Case { kMjStep, kEnv, kEnvPolicySmall, kEnvPolicyPaper };

const char* CaseName(Case c) {
  switch (c) {
    case Case::kMjStep:
      return "mj_step";
    case Case::kEnv:
      return "env_step";
    case Case::kEnvPolicySmall:
      return "env_step+policy[256x2]";
    case Case::kEnvPolicyPaper:
      return "env_step+policy[512x4]";
  }
  return "?";
}

// Steps per second of one thread running case `c` for `seconds`.
double RunOne(const Options& o, Case c) {
  omp_set_num_threads(1);  // one core per actor: the threads below are the parallelism
  auto env = actor::MakeMazeEnv(o.env);
  if (!env.ok()) return 0;
  actor::PointMazeEnv& e = **env;
  const int obs_dim = e.spec().obs_dim, act_dim = e.spec().action_dim;
  std::unique_ptr<actor::OneStepPolicy> policy;
  if (c == Case::kEnvPolicySmall || c == Case::kEnvPolicyPaper) {
    const std::vector<int> hidden = c == Case::kEnvPolicySmall
                                        ? std::vector<int>{256, 256}
                                        : std::vector<int>{512, 512, 512, 512};
    policy = std::make_unique<actor::OneStepPolicy>(
        obs_dim, act_dim,
        nn::MlpSpec{.input_dim = obs_dim + act_dim, .hidden = hidden, .output_dim = act_dim});
    // Small random weights: the speed does not depend on them.
    std::vector<float> w(policy->weight_count());
    Rng init(3);
    for (float& v : w) v = static_cast<float>(init.Uniform(-0.05, 0.05));
    if (!policy->SetWeights(w.data(), w.size()).ok()) return 0;
  }
  auto model = actor::MazeModel(*e.maze().map);
  actor::DataPtr data = actor::MakeData(model->get());
  Rng rng(1);
  float obs[2], action[2];
  std::uint64_t seed = 0;
  e.Reset(seed++, obs);
  long steps = 0;
  perf::Stopwatch sw;
  while (sw.Seconds() < o.seconds) {
    for (int k = 0; k < 256; ++k) {
      switch (c) {
        case Case::kMjStep:
          data->qvel[0] = 1.0;
          data->qvel[1] = 0.5;
          mj_step(model->get(), data.get());
          if (steps % 1000 == 0) mj_resetData(model->get(), data.get());
          break;
        case Case::kEnv:
        case Case::kEnvPolicySmall:
        case Case::kEnvPolicyPaper: {
          if (policy) {
            policy->Act(obs, action, rng);
          } else {
            action[0] = static_cast<float>(rng.Uniform(-1, 1));
            action[1] = static_cast<float>(rng.Uniform(-1, 1));
          }
          const actor::StepResult r = e.Step(action, obs);
          if (r.terminated || r.truncated) e.Reset(seed++, obs);
          break;
        }
      }
      ++steps;
    }
  }
  return static_cast<double>(steps) / sw.Seconds();
}

// Aggregate steps/s of `threads` threads, each running case `c`.
double RunThreads(const Options& o, Case c, int threads) {
  std::vector<double> rates(static_cast<std::size_t>(threads));
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back([&, t] { rates[t] = RunOne(o, c); });
  for (auto& th : pool) th.join();
  double total = 0;
  for (double r : rates) total += r;
  return total;
}

int Run(const Options& o) {
  auto env = actor::MakeEnv(o.env);
  if (!env.ok()) {
    std::cerr << "dfc bench env: " << env.status().message() << std::endl;
    return 2;
  }
  if (!o.json) {
    std::printf(
        "dfc bench env: %s, %.1f s per case; steps/s summed over threads (each thread "
        "its own env and policy)\n",
        o.env.c_str(), o.seconds);
    std::printf("%-26s %14s %14s %8s %14s\n", "case", "1 thread", "2 threads", "2t/1t",
                "vs mj_step");
  }
  double mj_step_1t = 0;
  for (Case c : {Case::kMjStep, Case::kEnv, Case::kEnvPolicySmall, Case::kEnvPolicyPaper}) {
    const double one = RunThreads(o, c, 1);
    const double two = RunThreads(o, c, 2);
    if (c == Case::kMjStep) mj_step_1t = one;
    // An env step is 5 physics substeps: its physical limit is mj_step's rate / 5.
    const double vs = c == Case::kMjStep ? 1.0 : one * 5.0 / mj_step_1t;
    if (o.json) {
      std::cout << nlohmann::json{{"case", CaseName(c)},
                                  {"env", o.env},
                                  {"steps_per_s_1t", one},
                                  {"steps_per_s_2t", two},
                                  {"physics_fraction_of_mj_step", vs}}
                       .dump()
                << std::endl;
    } else {
      std::printf("%-26s %14.0f %14.0f %8.2f %13.0f%%\n", CaseName(c), one, two, two / one,
                  100.0 * vs);
    }
  }
  if (!o.json) {
    std::printf(
        "vs mj_step: env steps/s x 5 substeps over raw mj_step/s on 1 thread (100%% = "
        "only physics)\n");
  }
  return 0;
}

}  // namespace

void AddBenchEnvCommand(CLI::App& bench) {
  auto o = std::make_shared<Options>();
  CLI::App* cmd = bench.add_subcommand(
      "env", "Env steps/s with one-step-policy inference per thread, beside raw mj_step");
  cmd->add_option("--env", o->env, "Task")->capture_default_str();
  cmd->add_option("--seconds", o->seconds, "Seconds per case and thread count")
      ->check(CLI::Range(0.05, 60.0))
      ->capture_default_str();
  cmd->add_flag("--json", o->json,
                "One JSON object per case: case, steps_per_s_1t, steps_per_s_2t, "
                "physics_fraction_of_mj_step");
  OnRun(cmd, [o] { return Run(*o); });
}

}  // namespace dfc::deploy
