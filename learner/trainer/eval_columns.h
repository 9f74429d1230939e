// The columns every evaluation log (RUN_DIR/eval.csv) starts with, in this order, whoever
// evaluated: `dfc train` in-process (TrainEval) or the learner role from its actors' answers
// (EvalAggregator). Each appends its own columns after these (`dfc train`: eval_seconds; the
// learner: actors, policy_version, online). `dfc report` and `dfc plot` read them by name.
//
// Pure functions on values; safe from any thread.
#pragma once

#include "learner/trainer/trainer.h"  // MetricsRow

namespace dfc::learner {

struct EvalColumns {
  double success = 0;  // percent of the episodes
  double success_std = 0;
  double return_mean = 0;
  double return_std = 0;
  double length_mean = 0;
  int episodes = 0;
};

// A row holding the shared columns; the caller appends its own and logs it.
inline MetricsRow EvalRow(const EvalColumns& e) {
  return {{"success", e.success},         {"success_std", e.success_std},
          {"return_mean", e.return_mean}, {"return_std", e.return_std},
          {"length_mean", e.length_mean}, {"episodes", static_cast<double>(e.episodes)}};
}

}  // namespace dfc::learner
