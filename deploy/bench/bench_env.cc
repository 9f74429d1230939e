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

#include "actor/envs/manip_robot_mjcf.h"
#include "actor/envs/registry.h"
#include "actor/envs/ur5e_ik.h"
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

enum class Case {
  kMjStep,
  kIk,  // manipulation only: the controller's IK, a part of its own (no mj_step in it)
  kPolicySmall,
  kPolicyPaper,
  kEnv,
  kEnvPolicySmall,
  kEnvPolicyPaper
};

const char* CaseName(Case c) {
  switch (c) {
    case Case::kMjStep:
      return "mj_step";
    case Case::kIk:
      return "ik";
    case Case::kPolicySmall:
      return "policy[256x2]";
    case Case::kPolicyPaper:
      return "policy[512x4]";
    case Case::kEnv:
      return "env_step";
    case Case::kEnvPolicySmall:
      return "env_step+policy[256x2]";
    case Case::kEnvPolicyPaper:
      return "env_step+policy[512x4]";
  }
  return "?";
}

bool Small(Case c) { return c == Case::kPolicySmall || c == Case::kEnvPolicySmall; }
bool Paper(Case c) { return c == Case::kPolicyPaper || c == Case::kEnvPolicyPaper; }

// Solves per second of one thread of the manipulation controller's IK (actor/envs/ur5e_ik.h) on
// the arm-only model: from a configuration near home to the attachment pose of a configuration
// up to 0.05 rad per joint away (about what one env step asks: a pinch move of at most 5 cm and
// 0.3 rad of yaw).
double RunIk(const Options& o) {
  auto arm = actor::ManipArmModel();
  if (!arm.ok()) return 0;
  actor::Ur5eIk ik(*arm);
  Rng rng(2);
  double q0[6], q1[6], q[6], pos[3], quat[4];
  long solves = 0;
  perf::Stopwatch sw;
  while (sw.Seconds() < o.seconds) {
    for (int k = 0; k < 64; ++k) {
      for (int j = 0; j < 6; ++j) {
        q0[j] = actor::kArmHome[j] + rng.Uniform(-0.5, 0.5);
        q1[j] = q0[j] + rng.Uniform(-0.05, 0.05);
      }
      ik.Fk(q1, pos, quat);
      ik.Solve(pos, quat, q0, q);
      ++solves;
    }
  }
  return static_cast<double>(solves) / sw.Seconds();
}

// Steps per second of one thread running case `c` for `seconds`.
double RunOne(const Options& o, Case c) {
  omp_set_num_threads(1);  // one core per actor: the threads below are the parallelism
  if (c == Case::kIk) return RunIk(o);
  auto env = actor::MakeEnv(o.env);
  auto model = actor::EnvModel(o.env);
  if (!env.ok() || !model.ok()) return 0;
  actor::Env& e = **env;
  const int obs_dim = e.spec().obs_dim, act_dim = e.spec().action_dim;
  std::unique_ptr<actor::OneStepPolicy> policy;
  if (Small(c) || Paper(c)) {
    const std::vector<int> hidden =
        Small(c) ? std::vector<int>{256, 256} : std::vector<int>{512, 512, 512, 512};
    policy = std::make_unique<actor::OneStepPolicy>(
        obs_dim, act_dim,
        nn::MlpSpec{.input_dim = obs_dim + act_dim, .hidden = hidden, .output_dim = act_dim});
    // Small random weights: the speed does not depend on them.
    std::vector<float> w(policy->weight_count());
    Rng init(3);
    for (float& v : w) v = static_cast<float>(init.Uniform(-0.05, 0.05));
    if (!policy->SetWeights(w.data(), w.size()).ok()) return 0;
  }
  const mjModel* m = model->get();
  actor::DataPtr data = actor::MakeData(m);
  // The arm's actuators are position servos: hold it near its home pose (and the gripper
  // anywhere in 0..255) rather than at random angles.
  const bool arm = actor::EnvSubsteps(o.env) == actor::kManipSubsteps;
  auto home = [&] {
    for (int j = 0; j < actor::kArmJoints; ++j) data->qpos[j] = actor::kArmHome[j];
  };
  if (arm) home();
  Rng rng(1);
  std::vector<float> obs(obs_dim), action(act_dim);
  std::uint64_t seed = 0;
  e.Reset(seed++, obs.data());
  long steps = 0;
  perf::Stopwatch sw;
  while (sw.Seconds() < o.seconds) {
    for (int k = 0; k < 256; ++k) {
      switch (c) {
        case Case::kMjStep:
          // The model's own dynamics: a random control (the ant) or a velocity (the point).
          for (int u = 0; u < m->nu; ++u) data->ctrl[u] = rng.Uniform(-1, 1);
          if (arm) {
            for (int j = 0; j < actor::kArmJoints; ++j) {
              data->ctrl[j] = actor::kArmHome[j] + rng.Uniform(-0.1, 0.1);
            }
            data->ctrl[actor::kGripperActuator] = rng.Uniform(0, 255);
          }
          if (m->nu == 0) {
            data->qvel[0] = 1.0;
            data->qvel[1] = 0.5;
          }
          mj_step(m, data.get());
          if (steps % 1000 == 0) {
            mj_resetData(m, data.get());
            if (arm) home();
          }
          break;
        case Case::kIk:
          break;  // RunIk
        case Case::kPolicySmall:
        case Case::kPolicyPaper:
          policy->Act(obs.data(), action.data(), rng);
          obs[0] = action[0];  // a dependency, so the forward passes are not elided
          break;
        case Case::kEnv:
        case Case::kEnvPolicySmall:
        case Case::kEnvPolicyPaper: {
          if (policy) {
            policy->Act(obs.data(), action.data(), rng);
          } else {
            for (float& a : action) a = static_cast<float>(rng.Uniform(-1, 1));
          }
          const actor::StepResult r = e.Step(action.data(), obs.data());
          if (r.terminated || r.truncated) e.Reset(seed++, obs.data());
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
  const int substeps = actor::EnvSubsteps(o.env);
  // Manipulation envs solve an IK every step: a timed part of its own.
  const bool ik_part = substeps == actor::kManipSubsteps;
  if (!o.json) {
    std::printf(
        "dfc bench env: %s, %.1f s per case; steps/s summed over threads (each thread "
        "its own env and policy)\n",
        o.env.c_str(), o.seconds);
    std::printf("%-26s %14s %14s %8s %14s\n", "case", "1 thread", "2 threads", "2t/1t", "vs parts");
  }
  // Seconds per step on 1 thread of the parts an actor's step is made of.
  double mj_step_s = 0, ik_s = 0, policy_small_s = 0, policy_paper_s = 0;
  for (Case c : {Case::kMjStep, Case::kIk, Case::kPolicySmall, Case::kPolicyPaper, Case::kEnv,
                 Case::kEnvPolicySmall, Case::kEnvPolicyPaper}) {
    if (c == Case::kIk && !ik_part) continue;
    const double one = RunThreads(o, c, 1);
    const double two = RunThreads(o, c, 2);
    if (c == Case::kMjStep) mj_step_s = 1 / one;
    if (c == Case::kIk) ik_s = 1 / one;
    if (c == Case::kPolicySmall) policy_small_s = 1 / one;
    if (c == Case::kPolicyPaper) policy_paper_s = 1 / one;
    // An env step's parts: `substeps` mj_steps, the IK (manipulation) and, with a policy, one
    // forward pass. The ratio is the env step's time over theirs (1.0 = nothing but the parts).
    const double parts = substeps * mj_step_s + ik_s + (Small(c) ? policy_small_s : 0) +
                         (Paper(c) ? policy_paper_s : 0);
    const bool env_case =
        c == Case::kEnv || c == Case::kEnvPolicySmall || c == Case::kEnvPolicyPaper;
    const double vs_parts = env_case ? (1 / one) / parts : 1.0;
    if (o.json) {
      std::cout << nlohmann::json{{"case", CaseName(c)},   {"env", o.env},
                                  {"steps_per_s_1t", one}, {"steps_per_s_2t", two},
                                  {"substeps", substeps},  {"cost_vs_parts", vs_parts}}
                       .dump()
                << std::endl;
    } else if (env_case) {
      std::printf("%-26s %14.0f %14.0f %8.2f %13.2fx\n", CaseName(c), one, two, two / one,
                  vs_parts);
    } else {
      std::printf("%-26s %14.0f %14.0f %8.2f\n", CaseName(c), one, two, two / one);
    }
  }
  if (!o.json) {
    std::printf(
        "vs parts: an env step's time over %d mj_steps%s plus (with a policy) one forward "
        "pass,\neach timed alone above on 1 thread (1.00x = nothing but the parts)\n",
        substeps, ik_part ? ", one IK solve (ik: solves/s)" : "");
  }
  return 0;
}

}  // namespace

void AddBenchEnvCommand(CLI::App& bench) {
  auto o = std::make_shared<Options>();
  CLI::App* cmd = bench.add_subcommand(
      "env",
      "Env steps/s with one-step-policy inference per thread, beside raw mj_step, the "
      "manipulation controller's IK (cube / scene / puzzle envs) and the policy's forward pass "
      "alone");
  cmd->add_option("--env", o->env, "Task")->capture_default_str();
  cmd->add_option("--seconds", o->seconds, "Seconds per case and thread count")
      ->check(CLI::Range(0.05, 60.0))
      ->capture_default_str();
  cmd->add_flag("--json", o->json,
                "One JSON object per case: case, steps_per_s_1t, steps_per_s_2t, substeps, "
                "cost_vs_parts");
  OnRun(cmd, [o] { return Run(*o); });
}

}  // namespace dfc::deploy
