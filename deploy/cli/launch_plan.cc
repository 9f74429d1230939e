#include "deploy/cli/launch_plan.h"

#include <sstream>

namespace dfc::deploy {

bool HasRole(const std::string& roles, const std::string& role) {
  std::stringstream ss(roles);
  std::string r;
  while (std::getline(ss, r, ',')) {
    if (r == role) return true;
  }
  return false;
}

std::vector<ChildSpec> LaunchChildSpecs(const LaunchFlags& f, const learner::RunConfig& cfg,
                                        const learner::O2oPlan& plan, const LaunchInputs& in) {
  const std::vector<std::string> dds = DdsArgs(f.dds);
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
                 "--min-size", std::to_string(in.online_warmup), "--online-rows",
                 // The limiter lets the actors run ahead of the learner by a little.
                 std::to_string(plan.online_steps + in.online_warmup + 16 * 1024), "--snapshot",
                 in.out + "/replay.dfcsnap", "--snapshot-every", std::to_string(f.snapshot_every_s),
                 "--seed", std::to_string(cfg.seed())});
    specs.push_back({.name = "replay", .args = with_dds(args), .max_restarts = 10});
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
    // Last, so it wins over a --set threads=N before it.
    if (f.learner_threads > 0) {
      args.insert(args.end(), {"--set", "threads=" + std::to_string(f.learner_threads)});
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
      specs.push_back({.name = "actor-" + std::to_string(id),
                       .args = with_dds({"actor", "--env", env, "--id", std::to_string(id),
                                         "--noise", std::to_string(in.actor_noise), "--seed",
                                         std::to_string(cfg.seed() * 1000 + id)}),
                       .pass_incarnation = true,
                       .max_restarts = 20});
    }
  }
  return specs;
}

}  // namespace dfc::deploy
