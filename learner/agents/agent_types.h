// From an agent's name to its class: AgentTypes<T> lists the agent classes in kAgentKinds' order
// (learner/agents/agent_registry.h), and VisitAgentType calls a generic callable with the class
// a name stands for. MakeAgent (float) and `dfc trace` (float and double) dispatch through it,
// so neither spells the names again. AgentRegistryTest checks that each class's name() is its
// entry's.
//
// Header-only templates; no state. Including this pulls in every agent's header.
#pragma once

#include <cstddef>
#include <string_view>
#include <tuple>
#include <utility>

#include "learner/agents/agent_registry.h"
#include "learner/agents/dc.h"
#include "learner/agents/dfc.h"
#include "learner/agents/fc.h"
#include "learner/agents/fql.h"
#include "learner/agents/sac.h"

namespace dfc::learner {

template <typename T>
using AgentTypes = std::tuple<FqlAgent<T>, DfcAgent<T>, FcAgent<T>, DcAgent<T>, SacAgent<T>>;

static_assert(std::tuple_size_v<AgentTypes<float>> == kAgentKinds.size(),
              "AgentTypes and kAgentKinds list the same agents, in the same order");

// Calls `f.template operator()<Impl>()` for the class `name` stands for and returns what it
// returns; returns `unknown` when no agent has that name.
template <typename T, typename F, typename R>
R VisitAgentType(std::string_view name, F&& f, R unknown) {
  return [&]<std::size_t... I>(std::index_sequence<I...>)->R {
    R out = std::move(unknown);
    // The fold stops at the first match (|| short-circuits).
    static_cast<void>(
        ((kAgentKinds[I].name == name &&
          (out = f.template operator()<std::tuple_element_t<I, AgentTypes<T>>>(), true)) ||
         ...));
    return out;
  }
  (std::make_index_sequence<kAgentKinds.size()>{});
}

}  // namespace dfc::learner
