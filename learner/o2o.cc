#include "learner/o2o.h"

#include <algorithm>
#include <sstream>

#include "learner/agent_options.h"

namespace dfc::learner {
namespace {

std::string FromConfig(const RunConfig& cfg, const std::string& field) {
  return "config " + field + (cfg.preset().empty() ? "" : "; presets " + cfg.preset());
}

std::string Num(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

}  // namespace

O2oPlan PlanO2o(const RunConfig& cfg, std::int64_t flag_offline, std::int64_t flag_online) {
  O2oPlan p;
  p.offline_steps = flag_offline >= 0 ? flag_offline : cfg.o2o_offline_steps();
  p.offline_from =
      flag_offline >= 0 ? std::string("--offline-steps") : FromConfig(cfg, "o2o_offline_steps");
  if (flag_offline < 0 && cfg.agent().agent() == "sac" && cfg.dataset().empty()) {
    p.offline_steps = 0;
    p.offline_from = "sac without a dataset: online from scratch";
  }
  p.online_steps = flag_online >= 0 ? flag_online : cfg.online_steps();
  p.online_from =
      flag_online >= 0 ? std::string("--online-steps") : FromConfig(cfg, "online_steps");
  p.alpha = O2oRunConfig(cfg).agent().alpha();
  p.alpha_from = cfg.o2o_alpha() > 0 ? FromConfig(cfg, "o2o_alpha") + "; offline runs use " +
                                           Num(cfg.agent().alpha())
                                     : FromConfig(cfg, "agent.alpha") + "; o2o_alpha 0 keeps it";
  if (cfg.agent().agent() == "sac") p.alpha_from = "unused by sac, whose temperature is learned";
  return p;
}

bool FromScratch(const RunConfig& cfg, const O2oPlan& plan) {
  return plan.offline_steps == 0 && cfg.dataset().empty();
}

std::int64_t OnlineWarmup(const RunConfig& cfg, const O2oPlan& plan) {
  if (cfg.online_warmup() >= 0) return std::max<std::int64_t>(1, cfg.online_warmup());
  return FromScratch(cfg, plan) ? kFromScratchWarmup : 1;
}

RunConfig O2oRunConfig(const RunConfig& cfg) {
  RunConfig out = cfg;
  if (cfg.o2o_alpha() > 0) out.mutable_agent()->set_alpha(cfg.o2o_alpha());
  return out;
}

RunConfig ResolvedRunConfig(const RunConfig& cfg, const O2oPlan& plan) {
  RunConfig out = cfg;
  out.mutable_agent()->set_exploration_noise(ExplorationNoise(cfg.agent()));
  out.set_online_warmup(OnlineWarmup(cfg, plan));
  return out;
}

RunConfig LearnerRunConfig(const RunConfig& cfg, const O2oPlan& plan) {
  return ResolvedRunConfig(plan.online_steps > 0 ? O2oRunConfig(cfg) : cfg, plan);
}

std::string O2oPlan::Describe() const {
  return std::to_string(offline_steps) + " offline steps (" + offline_from + "), " +
         std::to_string(online_steps) + " online (" + online_from + "), alpha " + Num(alpha) +
         " in both phases (" + alpha_from + ")";
}

}  // namespace dfc::learner
