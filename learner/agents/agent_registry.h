// The one list of dfc's agents: each one's name (AgentConfig.agent, --agent) and whether the
// PyTorch step reference (tests/reference/step_reference.py) covers it. MakeAgent, `dfc trace`'s
// dispatcher (learner/agents/agent_types.h maps a name to its class), the config's validation and
// the commands' help texts are all made from this table, so an agent added here is known everywhere
// at once.
//
// Constant data and pure functions; safe from any thread.
#pragma once

#include <array>
#include <string>
#include <string_view>

namespace dfc::learner {

struct AgentKind {
  std::string_view name;
  // Why `dfc trace` refuses the agent: the reference has no model of it. Empty: covered.
  std::string_view no_reference;
};

// In the order of AgentTypes (learner/agents/agent_types.h), which pairs each with its class.
inline constexpr std::array<AgentKind, 5> kAgentKinds = {{
    {"fql", ""},  // Flow Q-Learning
    {"dfc", ""},  // the Distributional Flow Critic
    {"fc", ""},   // ablation: DFC's flow critic alone
    {"dc", ""},   // ablation: DFC's main critic alone
    {"sac",       // soft actor-critic (online from scratch)
     "the PyTorch step reference (tests/reference/step_reference.py) models FQL's flow actor and "
     "the flow critics only, not SAC's Gaussian actor and learned temperature"},
}};

// The kind named `name`, or nullptr.
constexpr const AgentKind* FindAgentKind(std::string_view name) {
  for (const AgentKind& k : kAgentKinds) {
    if (k.name == name) return &k;
  }
  return nullptr;
}

// Every agent's name with `sep` between them: "fql, dfc, fc, dc, sac".
inline std::string AgentNames(std::string_view sep = ", ") {
  std::string out;
  for (const AgentKind& k : kAgentKinds) {
    if (!out.empty()) out += sep;
    out += k.name;
  }
  return out;
}

// The names the step reference covers, the same way.
inline std::string ReferencedAgentNames(std::string_view sep = ", ") {
  std::string out;
  for (const AgentKind& k : kAgentKinds) {
    if (!k.no_reference.empty()) continue;
    if (!out.empty()) out += sep;
    out += k.name;
  }
  return out;
}

}  // namespace dfc::learner
