// What the agents' parts share: CriticMlpSpec, the shape of every critic network, and
// AppendNetworkState, a network's checkpoint tensors under one prefix, the same names in every
// agent: <prefix>/params, <prefix>/target (when it has an EMA target), <prefix>/adam_m, adam_v.
#pragma once

#include <string>
#include <vector>

#include "common/nn/adam.h"
#include "common/nn/mlp.h"
#include "learner/agents/agent.h"

namespace dfc::learner {

// A critic MLP (the hidden widths, critic_layer_norm) reading [s | a | extra_inputs columns].
inline nn::MlpSpec CriticMlpSpec(const AgentOptions& o, int extra_inputs, int outputs) {
  return {.input_dim = o.obs_dim + o.action_dim + extra_inputs,
          .hidden = o.hidden,
          .output_dim = outputs,
          .layer_norm = o.critic_layer_norm};
}

template <typename T>
void AppendNetworkState(std::vector<StateTensorT<T>>& out, const std::string& prefix,
                        nn::Mlp<T>& net, nn::Adam<T>& adam, nn::Mlp<T>* target = nullptr) {
  out.push_back({prefix + "/params", net.params().data(), net.params().size()});
  if (target != nullptr) {
    out.push_back({prefix + "/target", target->params().data(), target->params().size()});
  }
  out.push_back({prefix + "/adam_m", adam.first_moment().data(), adam.first_moment().size()});
  out.push_back({prefix + "/adam_v", adam.second_moment().data(), adam.second_moment().size()});
}

}  // namespace dfc::learner
