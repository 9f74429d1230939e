#include "learner/agent_options.h"

#include "learner/config.h"

namespace dfc::learner {

AgentOptions AgentOptionsFromConfig(const RunConfig& config, int obs_dim, int action_dim) {
  const AgentConfig& a = config.agent();
  AgentOptions o;
  o.agent = a.agent();
  o.obs_dim = obs_dim;
  o.action_dim = action_dim;
  o.hidden = HiddenDims(a);
  o.actor_layer_norm = a.actor_layer_norm();
  o.critic_layer_norm = a.critic_layer_norm();
  o.discount = a.discount();
  o.target_tau = a.target_tau();
  o.alpha = a.alpha();
  o.flow_steps = a.flow_steps();
  o.q_agg_min = a.q_agg() == "min";
  o.num_critics = a.num_critics();
  o.normalize_q_loss = a.normalize_q_loss();
  o.actor_lr = a.actor_lr();
  o.critic_lr = a.critic_lr();
  o.flow_critic_lr = a.flow_critic_lr();
  o.num_return_samples = a.num_return_samples();
  o.quantile_head = a.main_critic() == "quantile_head";
  o.huber_kappa = a.huber_kappa();
  o.tau_per_sample = a.tau_per_sample();
  o.return_ode_strassen = a.return_ode_matmul() == "strassen";
  // Validate (config.cc) has refused any other name; fp32 stays the default regardless.
  nn::ParseMatmulPrecision(a.matmul_precision(), &o.matmul_precision);
  o.batch_size = a.batch_size();
  o.seed = static_cast<std::uint64_t>(config.seed());
  return o;
}

double ExplorationNoise(const AgentConfig& agent) {
  if (agent.exploration_noise() >= 0) return agent.exploration_noise();
  return agent.agent() == "fql" || agent.agent() == "sac" ? 0.0 : kDfcExplorationNoise;
}

std::string ExplorationNoiseSource(const AgentConfig& agent) {
  return agent.exploration_noise() >= 0 ? "config exploration_noise"
                                        : "the default for " + agent.agent();
}

}  // namespace dfc::learner
