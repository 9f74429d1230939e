#include "learner/trainer/train_eval.h"

#include <cstdio>
#include <utility>

#include "actor/envs/registry.h"
#include "actor/rollout.h"
#include "common/nn/matmul_precision.h"
#include "common/perf/stats.h"
#include "learner/trainer/acting_policy.h"
#include "learner/trainer/eval_columns.h"
#include "learner/trainer/run_seeds.h"

namespace dfc::learner {

StatusOr<std::unique_ptr<TrainEval>> TrainEval::Make(TrainingRun& run) {
  std::unique_ptr<TrainEval> e(new TrainEval(run));
  const RunConfig& cfg = run.config();
  const AgentOptions& agent = run.agent().options();
  if (cfg.eval_every() <= 0 || cfg.env().empty()) return e;
  auto env = actor::MakeEnv(cfg.env());
  if (!env.ok()) return e;  // not a simulated task (e.g. a D4RL name): nothing to evaluate in
  if ((*env)->spec().obs_dim != agent.obs_dim || (*env)->spec().action_dim != agent.action_dim) {
    return Status::Error("env " + cfg.env() + " does not match the dataset's dims");
  }
  e->env_ = std::move(env).value();
  DFC_ASSIGN_OR_RETURN(e->policy_, MakeActingPolicy(run.agent()));
  DFC_ASSIGN_OR_RETURN(e->log_, run.OpenEvalLog());
  return e;
}

bool TrainEval::Due(std::int64_t step, std::int64_t last) const {
  return env_ && (step % run_.config().eval_every() == 0 || step == last);
}

StatusOr<std::string> TrainEval::Run(std::int64_t step) {
  DFC_RETURN_IF_ERROR(RefreshActingPolicy(run_.agent(), *policy_));
  policy_->set_deterministic(true);
  perf::Stopwatch sw;
  const actor::EvalSummary s = actor::Evaluate(*env_, *policy_, run_.config().eval_episodes(),
                                               TrainEvalSeed(run_.config().seed(), step));
  MetricsRow row = EvalRow({.success = s.success,
                            .success_std = s.success_std,
                            .return_mean = s.mean_return,
                            .return_std = s.return_std,
                            .length_mean = s.mean_length,
                            .episodes = s.episodes});
  row.emplace_back("eval_seconds", sw.Seconds());
  DFC_RETURN_IF_ERROR(log_->Log(step, row));
  // The acting precision is the actors' (the run's agent.matmul_precision): said with the result.
  char line[320];
  std::snprintf(line, sizeof(line),
                "eval step %lld: success %.1f +- %.1f, return %.1f (%d eps), acting in %s",
                static_cast<long long>(step), s.success, s.success_std, s.mean_return, s.episodes,
                nn::DescribePrecision(run_.agent().options().matmul_precision).c_str());
  return std::string(line);
}

}  // namespace dfc::learner
