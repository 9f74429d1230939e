// An offline-to-online run's plan: the two phases' step counts and the one alpha both phases
// use, from the run config (o2o_offline_steps, online_steps, o2o_alpha: learner/config.proto)
// and the command line (--offline-steps / --online-steps), each with where it came from, so that
// `dfc launch` and `dfc learner` can say which one won.
//
// FQL's protocol (docs/presets.md): 1M offline steps then 1M online, for D4RL too; one alpha for
// the whole run, FQL's O2O value where its README gives one. Plain functions on values; safe to
// call concurrently.
#pragma once

#include <cstdint>
#include <string>

#include "learner/config.pb.h"

namespace dfc::learner {

// OGBench main_sac.py's seed_steps: transitions collected before an online-from-scratch run's
// first gradient step.
inline constexpr std::int64_t kFromScratchWarmup = 10000;

struct O2oPlan {
  std::int64_t offline_steps = 0;
  std::int64_t online_steps = 0;
  double alpha = 0;  // agent.alpha of the learner, in both phases
  // Where each value came from: "--offline-steps", "config o2o_offline_steps", ...
  std::string offline_from, online_from, alpha_from;

  // "5000 offline steps (--offline-steps), 1000000 online (config online_steps), alpha 100 in
  // both phases (config o2o_alpha; the offline alpha is 30)".
  std::string Describe() const;
};

// flag_offline / flag_online < 0: the flag was not given, the config's value is used, except
// that sac without a dataset runs online from scratch (0 offline steps).
O2oPlan PlanO2o(const RunConfig& cfg, std::int64_t flag_offline, std::int64_t flag_online);

// Whether a run with this plan starts from an empty replay: no offline steps and no dataset.
bool FromScratch(const RunConfig& cfg, const O2oPlan& plan);

// The replay's minimum online size before the first online sample (config online_warmup; -1:
// 10000 from scratch, OGBench's seed_steps, else 1).
std::int64_t OnlineWarmup(const RunConfig& cfg, const O2oPlan& plan);

// The config an O2O run's learner trains with: agent.alpha set to o2o_alpha when that is > 0.
// Idempotent (a resumed run's saved config gives itself back).
RunConfig O2oRunConfig(const RunConfig& cfg);

// `cfg` with its "-1 = the default" fields resolved to what a run with this plan uses:
// agent.exploration_noise (ExplorationNoise: 0 for fql and sac, 0.3 for dfc, fc and dc) and
// online_warmup (OnlineWarmup). What an O2O run's config.txt records, so that the file says
// the values the run used; idempotent, so a resumed run that reads its config.txt back resolves
// to the same values.
RunConfig ResolvedRunConfig(const RunConfig& cfg, const O2oPlan& plan);

// The config `dfc learner` trains a run of this plan with: O2oRunConfig's alpha when the plan has
// online steps, then ResolvedRunConfig. The one place `dfc launch`'s learner child derives its
// alpha and noise from the config flags launch passes it (tests/deploy/launch_plan_test.cc).
RunConfig LearnerRunConfig(const RunConfig& cfg, const O2oPlan& plan);

}  // namespace dfc::learner
