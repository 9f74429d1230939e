// LaunchPlan: what `dfc launch` starts, as a pure function of its flags and the run's config —
// the child processes' specs in start order (replay, learner, then actors; only the roles named),
// with their arguments and restart policies. `dfc launch` (launch_cmd.cc) builds the plan, then
// starts it under a Supervisor and watches it; tests check the plan without starting anything.
//
// Restart policies: the replay 10 restarts (it resumes from its snapshot and log; never given up
// for failing alike); the learner 5, with --resume, and essential (the run ends when it exits 0);
// each actor 20, told its incarnation; learner and actors are given up after 5 identical failures
// in a row (deploy/launcher/supervisor.h).
// Each actor records what it sent in RUN/actors/actor-ID.sent (ActorSentLogPath).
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
  double noise = -1;  // < 0: not given (the learner's agent.exploration_noise: DeriveLaunch)
  double snapshot_every_s = 30;
  bool no_wal = false;  // the replay runs without its write-ahead log (RUN/replay.wal)
  int prefetch = 4;
  std::int64_t publish_every = 100;
  int learner_threads = 0;          // > 0: the learner's OpenMP threads (--set threads=N)
  bool allow_fewer_actors = false;  // actors that fail for good do not fail the launch
};

// Whether the comma-separated `roles` name `role`.
bool HasRole(const std::string& roles, const std::string& role);

// The DDS participants a launch needs on its host, one per process (each takes one participant
// index of the host's domain; docs/running.md, "Scaling actors"): the replay and the learner when
// they run here, this host's actors, the launcher's own bus, and headroom for a `dfc monitor` and
// one DDS tool (ddsperf, cyclonedds ps) beside them.
inline constexpr int kParticipantHeadroom = 2;
struct HostParticipants {
  int replay = 0, learner = 0, actors = 0;
  int launcher = 1;
  int headroom = kParticipantHeadroom;
  int total() const { return replay + learner + actors + launcher + headroom; }
  std::string Describe() const;  // "the replay, the learner, 64 actors, the launcher and 2 spare"
};
HostParticipants CountHostParticipants(const LaunchFlags& flags);
// The most actors one host can start beside what else `flags` put there.
int MaxActorsOnHost(const LaunchFlags& flags);
// Ok, or the refusal of a plan one host cannot hold (more than dds::kMaxParticipantsPerHost
// participants), naming the limit and the fix (more hosts, each with --roles actors and its own
// --actor-id-base). `dfc launch` checks it before it starts anything (exit code 2).
Status CheckHostLimit(const LaunchFlags& flags);
// The DDS flags every process of the launch gets, the launcher's own bus included: with dfc's
// built-in config (no --dds-config) and no --dds-participants, sized to the plan's participants
// on this host, never below dds::kDefaultMaxParticipants (what a small run had before, which
// leaves room for several tools). A user's --dds-config or --dds-participants is kept as given
// (`dfc launch` warns when it is too small); CYCLONEDDS_URI, when set, wins over the size in
// every process (dds_flags.h, BaseConfig).
DdsFlags SizedDds(const LaunchFlags& flags);

// What `dfc launch` derives from its flags and the run's config (BuildRunConfig of the same
// flags) before it starts anything: the O2O plan (step counts, the alpha the learner will train
// with), the replay's online warmup, and who says the exploration noise.
//
// The noise is the learner's to say: it publishes its agent's (learner::ExplorationNoise) with
// the weights, and every actor, on any host, acts with it. So --noise goes to the learner when it
// runs here (as --set agent.exploration_noise=X: its config.txt records it and remote actors get
// it too), and to this host's actors only when the learner runs elsewhere (an override there).
// Without --noise no actor is told a noise: an actors-only host never guesses the agent.
struct LaunchDerivation {
  learner::O2oPlan plan;
  bool from_scratch = false;       // learner::FromScratch: no offline steps, no dataset
  std::int64_t online_warmup = 1;  // learner::OnlineWarmup: the replay's --min-size
  double learner_noise = -1;       // >= 0: the learner's --set agent.exploration_noise
  double actor_noise = -1;         // >= 0: this host's actors' --noise; < 0: the weights' value
  std::string noise_note;          // what launch says about the noise ("" without actor or learner)
};

LaunchDerivation DeriveLaunch(const LaunchFlags& flags, const learner::RunConfig& cfg);

// What the plan is made from besides the flags and the derivation: the absolute run directory and
// the dataset the replay loads (empty: an online run from scratch).
struct LaunchInputs {
  std::string out;
  std::string dataset;
};

// Where actor `actor_id` of the run in `out` records what it sent (dfc actor --sent-log).
std::string ActorSentLogPath(const std::string& out, int actor_id);

std::vector<ChildSpec> LaunchChildSpecs(const LaunchFlags& flags, const learner::RunConfig& cfg,
                                        const LaunchDerivation& derived, const LaunchInputs& in);

}  // namespace dfc::deploy
