// LaunchPlan: what `dfc launch` starts, as a pure function of its flags and the run's config —
// the child processes' specs in start order (replay, learner, then actors; only the roles named),
// with their arguments and restart policies. `dfc launch` (launch_cmd.cc) builds the plan, then
// starts it under a Supervisor and watches it; tests check the plan without starting anything.
//
// Restart policies: the replay 10 restarts (it resumes from its snapshot); the learner 5, with
// --resume, and essential (the run ends when it exits 0); each actor 20, told its incarnation.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "deploy/cli/config_flags.h"
#include "deploy/cli/dds_flags.h"
#include "deploy/launcher/supervisor.h"
#include "learner/config.pb.h"
#include "learner/o2o.h"

namespace dfc::deploy {

struct LaunchFlags {
  ConfigFlags config;
  DdsFlags dds;
  int actors = 2;
  std::int64_t offline_steps = -1;  // < 0: the config's o2o_offline_steps
  std::int64_t online_steps = -1;   // < 0: the config's online_steps
  std::string out;
  std::string init_from;  // the learner starts from this checkpoint (dfc learner --init-from)
  std::string roles = "replay,learner,actors";
  int actor_id_base = 0;
  double noise = -1;  // < 0: the config's (learner::ExplorationNoise)
  double snapshot_every_s = 30;
  int prefetch = 4;
  std::int64_t publish_every = 100;
  int learner_threads = 0;  // > 0: the learner's OpenMP threads (--set threads=N)
};

// Whether the comma-separated `roles` name `role`.
bool HasRole(const std::string& roles, const std::string& role);

// What the plan is made from besides the flags: the absolute run directory, the dataset the
// replay loads (empty: an online run from scratch), the replay's online warmup
// (learner::OnlineWarmup) and the actors' exploration noise.
struct LaunchInputs {
  std::string out;
  std::string dataset;
  std::int64_t online_warmup = 1;
  double actor_noise = 0;
};

std::vector<ChildSpec> LaunchChildSpecs(const LaunchFlags& flags, const learner::RunConfig& cfg,
                                        const learner::O2oPlan& plan, const LaunchInputs& in);

}  // namespace dfc::deploy
