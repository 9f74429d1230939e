#include "deploy/cli/launch_plan.h"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "common/dds/config.h"
#include "learner/agent_options.h"
#include "learner/config.h"

namespace dfc::deploy {

bool HasRole(const std::string& roles, const std::string& role) {
  std::stringstream ss(roles);
  std::string r;
  while (std::getline(ss, r, ',')) {
    if (r == role) return true;
  }
  return false;
}

std::string HostParticipants::Describe() const {
  std::string out;
  if (replay > 0) out += "the replay, ";
  if (learner > 0) out += "the learner, ";
  out += std::to_string(actors) + (actors == 1 ? " actor, " : " actors, ");
  return out + "the launcher and " + std::to_string(headroom) + " spare for a dfc monitor and a " +
         "DDS tool";
}

HostParticipants CountHostParticipants(const LaunchFlags& f) {
  HostParticipants p;
  p.replay = HasRole(f.roles, "replay") ? 1 : 0;
  p.learner = HasRole(f.roles, "learner") ? 1 : 0;
  p.actors = HasRole(f.roles, "actors") ? f.actors : 0;
  return p;
}

int MaxActorsOnHost(const LaunchFlags& f) {
  HostParticipants p = CountHostParticipants(f);
  p.actors = 0;
  return dds::kMaxParticipantsPerHost - p.total();
}

Status CheckHostLimit(const LaunchFlags& f) {
  const HostParticipants p = CountHostParticipants(f);
  if (p.total() <= dds::kMaxParticipantsPerHost) return Status::Ok();
  const int most = MaxActorsOnHost(f);
  return Status::Error(
      "--actors " + std::to_string(f.actors) + " needs " + std::to_string(p.total()) +
      " DDS participants on this host (" + p.Describe() + "), but one host offers at most " +
      std::to_string(dds::kMaxParticipantsPerHost) +
      " per domain (Cyclone's participant indices: ports 7400 + 250 * domain + 10 + 2 * index), "
      "so at most " +
      std::to_string(most) + " actors here. Spread the actors over more hosts: " +
      "start at most " + std::to_string(most) + " here and, on each other host, `dfc launch " +
      "--roles actors --actors K --actor-id-base B` with the same --domain and --tag and ids "
      "that do not overlap (docs/multi-host.md)");
}

DdsFlags SizedDds(const LaunchFlags& f) {
  DdsFlags d = f.dds;
  if (d.config.empty() && d.participants == 0) {
    d.participants =
        std::max(dds::kDefaultMaxParticipants,
                 std::min(CountHostParticipants(f).total(), dds::kMaxParticipantsPerHost));
  }
  return d;
}

LaunchDerivation DeriveLaunch(const LaunchFlags& f, const learner::RunConfig& cfg) {
  LaunchDerivation d;
  d.plan = learner::PlanO2o(cfg, f.offline_steps, f.online_steps);
  d.from_scratch = learner::FromScratch(cfg, d.plan);
  d.online_warmup = learner::OnlineWarmup(cfg, d.plan);
  const bool learner_here = HasRole(f.roles, "learner");
  const bool actors_here = HasRole(f.roles, "actors");
  char note[200] = "";
  if (learner_here) {
    if (f.noise >= 0) d.learner_noise = f.noise;
    // What the learner will publish: its config, with --noise set as above.
    learner::AgentConfig agent = cfg.agent();
    if (f.noise >= 0) agent.set_exploration_noise(f.noise);
    std::snprintf(note, sizeof(note), "actors explore with Gaussian noise std %g (%s)",
                  learner::ExplorationNoise(agent),
                  f.noise >= 0 ? "--noise; the learner publishes it with its weights"
                               : learner::ExplorationNoiseSource(agent).c_str());
  } else if (actors_here) {
    d.actor_noise = f.noise;
    if (f.noise >= 0) {
      std::snprintf(note, sizeof(note),
                    "actors explore with Gaussian noise std %g (--noise, over the learner's)",
                    f.noise);
    } else {
      std::snprintf(note, sizeof(note),
                    "actors explore with the noise the learner's weights carry (no --noise)");
    }
  }
  d.noise_note = note;
  return d;
}

std::string ActorSentLogPath(const std::string& out, int actor_id) {
  return out + "/actors/actor-" + std::to_string(actor_id) + ".sent";
}

std::vector<ChildSpec> LaunchChildSpecs(const LaunchFlags& f, const learner::RunConfig& cfg,
                                        const LaunchDerivation& d, const LaunchInputs& in) {
  const learner::O2oPlan& plan = d.plan;
  const std::vector<std::string> dds = DdsArgs(SizedDds(f));
  auto with_dds = [&](std::vector<std::string> args) {
    args.insert(args.end(), dds.begin(), dds.end());
    return args;
  };
  const std::string env = cfg.env();
  std::vector<ChildSpec> specs;
  if (HasRole(f.roles, "replay")) {
    std::vector<std::string> args = {"replay"};
    // No dataset: an online run from scratch; the replay takes its dims from the env.
    if (!in.dataset.empty()) args.insert(args.end(), {"--dataset", in.dataset});
    args.insert(args.end(),
                {"--env", env, "--batch-size", std::to_string(cfg.agent().batch_size()),
                 "--min-size", std::to_string(d.online_warmup), "--online-rows",
                 // The limiter lets the actors run ahead of the learner by a little.
                 std::to_string(plan.online_steps + d.online_warmup + 16 * 1024), "--snapshot",
                 in.out + "/replay.dfcsnap", "--snapshot-every", std::to_string(f.snapshot_every_s),
                 "--seed", std::to_string(cfg.seed())});
    // The log beside the snapshot: a replay killed between snapshots restarts with every batch
    // it acknowledged (docs/architecture.md, "Nothing lost on kill -9").
    if (!f.no_wal) args.insert(args.end(), {"--wal", in.out + "/replay.wal"});
    // No same-failure stop for the replay: kills of it cost nothing (the log), so a few in a row
    // must not end the run, and its 10 restarts already bound a crash loop.
    specs.push_back(
        {.name = "replay", .args = with_dds(args), .max_restarts = 10, .max_same_failures = 0});
  }
  if (HasRole(f.roles, "learner")) {
    std::vector<std::string> args = {"learner",
                                     "--out",
                                     in.out,
                                     "--offline-steps",
                                     std::to_string(plan.offline_steps),
                                     "--online-steps",
                                     std::to_string(plan.online_steps),
                                     "--prefetch",
                                     std::to_string(f.prefetch),
                                     "--publish-every",
                                     std::to_string(f.publish_every)};
    if (!f.init_from.empty()) args.insert(args.end(), {"--init-from", f.init_from});
    // The same config flags the user gave (the learner writes the effective config).
    if (!f.config.config_file.empty()) args.insert(args.end(), {"--config", f.config.config_file});
    for (const auto& p : f.config.presets) args.insert(args.end(), {"--preset", p});
    if (!f.config.agent.empty()) args.insert(args.end(), {"--agent", f.config.agent});
    args.insert(args.end(), {"--env", env});
    for (const auto& s : f.config.sets) args.insert(args.end(), {"--set", s});
    // Last, so they win over the user's --set threads=N / agent.exploration_noise=X.
    if (f.learner_threads > 0) {
      args.insert(args.end(), {"--set", "threads=" + std::to_string(f.learner_threads)});
    }
    if (d.learner_noise >= 0) {
      args.insert(args.end(),
                  {"--set", "agent.exploration_noise=" + learner::DoubleText(d.learner_noise)});
    }
    // Who shares this host's cores, for the learner's thread rule (common/cpu_cores.h).
    args.insert(args.end(),
                {"--actors-on-host", std::to_string(HasRole(f.roles, "actors") ? f.actors : 0)});
    if (HasRole(f.roles, "replay")) args.push_back("--replay-on-host");
    specs.push_back({.name = "learner",
                     .args = with_dds(args),
                     .restart_args = {"--resume"},
                     .max_restarts = 5,
                     .essential = true});
  }
  if (HasRole(f.roles, "actors")) {
    for (int i = 0; i < f.actors; ++i) {
      const int id = f.actor_id_base + i;
      std::vector<std::string> args = {"actor", "--env", env, "--id", std::to_string(id)};
      if (d.actor_noise >= 0)
        args.insert(args.end(), {"--noise", learner::DoubleText(d.actor_noise)});
      args.insert(args.end(), {"--seed", std::to_string(cfg.seed() * 1000 + id)});
      // What it sent, one file per actor (its incarnations appended): docs/running.md.
      args.insert(args.end(), {"--sent-log", ActorSentLogPath(in.out, id)});
      specs.push_back({.name = "actor-" + std::to_string(id),
                       .args = with_dds(args),
                       .pass_incarnation = true,
                       .max_restarts = 20});
    }
  }
  return specs;
}

}  // namespace dfc::deploy
