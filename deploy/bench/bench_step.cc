#include "deploy/bench/bench_step.h"

#include <omp.h>

#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "common/batch.h"
#include "common/columns.h"
#include "common/nn/gemm.h"
#include "common/nn/isa.h"
#include "common/nn/matmul_precision.h"
#include "common/nn/mlp.h"
#include "common/nn/precision_notice.h"
#include "common/perf/fma_peak.h"
#include "common/perf/stats.h"
#include "common/rng.h"
#include "deploy/cli/command.h"
#include "learner/agent_options.h"
#include "learner/agents/agent_registry.h"
#include "learner/config.h"
#include "learner/presets.h"

namespace dfc::deploy {
namespace {

struct Options {
  std::string agent = "dfc";
  std::vector<std::string> presets = {"paper"};
  std::vector<std::string> sets;
  std::vector<int> threads = {1, 2};
  int steps = 0;  // 0: 3 for DFC, 20 for FQL
  int obs_dim = 29;
  int action_dim = 8;
  bool json = false;
};

// A column of the benchmark's batch (common/columns.h), by its name: observations N(0, 1),
// actions uniform in [-1, 1], rewards -1, masks 1 (every row bootstraps, the full step's work),
// any other column 0.
void FillColumn(std::string_view name, AlignedBuffer<float>& column, Rng& rng) {
  for (float& v : column.span()) {
    if (name == "observations" || name == "next_observations") {
      v = static_cast<float>(rng.Normal());
    } else if (name == "actions") {
      v = static_cast<float>(rng.Uniform(-1, 1));
    } else {
      v = name == "rewards" ? -1.0f : name == "masks" ? 1.0f : 0.0f;
    }
  }
}

int Run(const Options& o) {
  learner::RunConfig config = learner::DefaultRunConfig();
  config.mutable_agent()->set_agent(o.agent);
  for (const auto& p : o.presets) {
    const Status s = learner::ApplyPreset(&config, p);
    if (!s.ok()) return std::cerr << "dfc bench step: " << s.message() << std::endl, 2;
  }
  for (const auto& a : o.sets) {
    const Status s = learner::ApplyOverride(&config, a);
    if (!s.ok()) return std::cerr << "dfc bench step: " << s.message() << std::endl, 2;
  }
  const Status valid = learner::Validate(config);
  if (!valid.ok()) return std::cerr << "dfc bench step: " << valid.message() << std::endl, 2;
  const learner::AgentOptions options =
      learner::AgentOptionsFromConfig(config, o.obs_dim, o.action_dim);
  const int steps = o.steps > 0 ? o.steps : (options.agent == "fql" ? 20 : 3);
  // --set matmul_precision=bf16_inference: the gradient-free passes' products (said per line).
  const std::string matmul = nn::DescribePrecision(options.matmul_precision);
  if (auto notice = nn::TakePrecisionFallbackNotice(options.matmul_precision)) {
    std::fprintf(stderr, "dfc bench step: %s\n", notice->c_str());
  }

  for (int threads : o.threads) {
    omp_set_num_threads(threads);
    DFC_ASSIGN_OR_FAIL(const auto made, learner::MakeAgent(options), "bench step", 2);
    learner::Agent& agent = *made;
    Batch batch = MakeBatch(options.batch_size, o.obs_dim, o.action_dim);
    Rng rng(1);
#define DFC_FILL_COLUMN(name, width) FillColumn(#name, batch.name, rng);
    DFC_TRANSITION_COLUMNS(DFC_FILL_COLUMN)
#undef DFC_FILL_COLUMN
    const perf::FmaPeak peak = perf::MeasureFmaPeak(threads);
    learner::StepMetrics metrics;
    metrics.reserve(16);
    if (!o.json) {
      std::fprintf(stderr, "%s, %d thread(s): warm-up step...\n", agent.name(), threads);
    }
    if (Status s = agent.TrainStep(batch, metrics); !s.ok()) {
      return std::cerr << "dfc bench step: " << s.message() << std::endl, 1;
    }
    std::vector<double> samples;
    for (int i = 0; i < steps; ++i) {
      perf::Stopwatch sw;
      if (Status s = agent.TrainStep(batch, metrics); !s.ok()) {
        return std::cerr << "dfc bench step: " << s.message() << std::endl, 1;
      }
      samples.push_back(sw.Seconds());
    }
    const perf::SampleStats t = perf::Summarize(samples);
    // The classical count, as the reference counts it: with the Strassen ODE, 7/8 of the ODE's
    // hidden-layer multiply-adds are done, so the rate is an effective one.
    const double gflop = 2.0 * agent.MacsPerStep() * 1e-9;
    // A bf16 ODE runs classically (common/nn/mlp.h, InferenceWorkspace): no Strassen label then.
    const bool strassen =
        (options.agent == "dfc" || options.agent == "fc") && options.return_ode_strassen &&
        nn::EffectivePrecision(options.matmul_precision) == nn::MatmulPrecision::kFp32 &&
        nn::StrassenEulerApplies({.input_dim = options.obs_dim + options.action_dim + 2,
                                  .hidden = options.hidden,
                                  .output_dim = 1,
                                  .layer_norm = options.critic_layer_norm});
    const nlohmann::json line = {{"agent", agent.name()},
                                 {"main_critic", config.agent().main_critic()},
                                 {"return_ode_matmul", strassen ? "strassen" : "classic"},
                                 {"threads", threads},
                                 {"steps", steps},
                                 {"seconds_per_step", t.median},
                                 {"seconds_min", t.min},
                                 {"seconds_max", t.max},
                                 {"gflop_per_step", gflop},
                                 {"gflops", gflop / t.median},
                                 {"fma_peak_gflops", peak.gflops},
                                 {"kernels", nn::KernelIsaName(nn::ActiveIsa())},
                                 {"gemm_kernel", nn::SgemmKernelName()},
                                 {"matmul_precision", matmul},
                                 {"peak_fraction", gflop / t.median / peak.gflops}};
    if (o.json) {
      std::cout << line.dump() << std::endl;
    } else {
      std::printf(
          "%-4s %-14s threads %d: %8.1f ms/step [%.1f-%.1f], %.1f GFLOP/step, %.1f GFLOP/s "
          "(%.0f%% of the %.0f GFLOP/s %s FMA peak, kernels %s; matmul %s)%s\n",
          agent.name(), options.agent == "dfc" ? config.agent().main_critic().c_str() : "", threads,
          t.median * 1e3, t.min * 1e3, t.max * 1e3, gflop, gflop / t.median,
          100.0 * gflop / t.median / peak.gflops, peak.gflops, peak.isa.c_str(),
          nn::SgemmKernelName().c_str(), matmul.c_str(),
          strassen ? "; return ODE by Strassen: classical GFLOP count, effective rate" : "");
    }
  }
  return 0;
}

}  // namespace

void AddBenchStepCommand(CLI::App& bench) {
  auto o = std::make_shared<Options>();
  CLI::App* cmd = bench.add_subcommand(
      "step", "Time one gradient step of an agent at the paper's size against the FMA peak");
  cmd->add_option("--agent", o->agent, learner::AgentNames())->capture_default_str();
  cmd->add_option("--preset", o->presets, "Presets applied in order (see learner/presets.h)")
      ->capture_default_str();
  cmd->add_option("--set", o->sets,
                  "Config override field=value, repeatable "
                  "(e.g. main_critic=quantile_head)");
  cmd->add_option("--threads", o->threads, "OpenMP thread counts, side by side")
      ->delimiter(',')
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--steps", o->steps, "Timed steps (default 3 for DFC, 20 for FQL)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--obs-dim", o->obs_dim, "Observation width (antmaze: 29)")
      ->capture_default_str();
  cmd->add_option("--action-dim", o->action_dim, "Action width (antmaze: 8)")
      ->capture_default_str();
  cmd->add_flag("--json", o->json, "One JSON object per thread count");
  OnRun(cmd, [o] { return Run(*o); });
}

}  // namespace dfc::deploy
