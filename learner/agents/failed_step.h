// What every agent's TrainStep shares to keep its contract, a failed step changes nothing
// (docs/architecture.md, "A failed step changes nothing"): the check of a recorded loss, the
// undoable Adam step of a part, the errors they give, and StepFault, the test seam that makes a
// chosen loss or gradient non-finite.
//
// A part (FlowActor, FlowCritic, MainCritic, CriticEnsemble) has TryAdamStep (nullptr, or the name
// of its network with a non-finite gradient), UndoStep, CommitStep and PoisonGradientForTesting.
// Stateless functions; thread-safety: as the agent that calls them.
#pragma once

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <utility>

#include "common/status.h"
#include "learner/agents/agent.h"

namespace dfc::learner {

// A test seam: the agent's next steps meet a non-finite loss or gradient. Unset (loss nullptr) in
// production, where it costs one pointer test per part per step.
struct StepFault {
  const char* loss = nullptr;  // the loss (metric name) whose part gets the fault
  bool gradient = false;       // false: that loss becomes value; true: one gradient element of
                               // the part's last-stepped network does
  double value = std::numeric_limits<double>::quiet_NaN();

  bool Hits(const char* name, bool on_gradient) const {
    return loss != nullptr && gradient == on_gradient && std::strcmp(loss, name) == 0;
  }
};

// What the errors of a failed step add: the agent is back where the step started.
inline constexpr const char* kStepUndone =
    "; the step was undone: every network, target, Adam moment and step counter, and the agent's "
    "random stream, are as before it";

// Applies the loss fault to a recorded metric; true when the metric is finite.
inline bool CheckedFinite(const StepFault& fault, std::pair<const char*, double>& metric) {
  if (fault.Hits(metric.first, /*on_gradient=*/false)) metric.second = fault.value;
  return std::isfinite(metric.second);
}

inline std::string NonFiniteLossError(const std::pair<const char*, double>& metric) {
  return std::string("non-finite ") + metric.first + " (" + std::to_string(metric.second) + ")" +
         kStepUndone;
}

inline std::string NonFiniteGradientError(const char* loss, const char* network) {
  return std::string("non-finite gradient of ") + loss + " in " + network + kStepUndone;
}

// For a step that computes every loss before it updates anything (FQL, SAC): OK, or an error
// naming the first non-finite metric, when nothing has been updated yet.
inline Status AllMetricsFinite(const StepMetrics& metrics) {
  for (const auto& [name, value] : metrics) {
    if (!std::isfinite(value)) {
      return Status::Error(std::string("non-finite ") + name + " (" + std::to_string(value) +
                           "); nothing was updated");
    }
  }
  return Status::Ok();
}

// The part's undoable Adam step, after the gradient fault if it hits `loss`: nullptr, or the name
// of the network whose gradient is not finite (the part is then pending, for UndoStep).
template <typename T, typename Part>
const char* TryPartStep(const StepFault& fault, const char* loss, Part& part) {
  if (fault.Hits(loss, /*on_gradient=*/true)) {
    part.PoisonGradientForTesting(static_cast<T>(fault.value));
  }
  return part.TryAdamStep();
}

}  // namespace dfc::learner
