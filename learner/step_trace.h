// WriteStepTrace: one gradient step of an agent, written out whole for an independent reference
// (tests/reference/step_reference.py) to recompute: the parameters of every network (targets and
// Adam moments included) before the step, the batch, the step's random draws, its losses, the
// gradients before Adam and the parameters after the update. The format is specified in
// tests/reference/README.md (docs for users: docs/reference.md).
//
// The traced step comes after `warm_steps` ordinary steps on random batches, so that the target
// networks differ from the online ones and the Adam moments are non-zero, which is what lets the
// reference tell a target network from an online one, or a step count from another.
//
// A diagnostic, not a training path: it allocates freely. Stateless free functions; safe to call
// concurrently with different paths.
#pragma once

#include <cstdint>
#include <string>

#include "common/status.h"
#include "learner/config.pb.h"

namespace dfc::learner {

struct StepTraceOptions {
  int obs_dim = 5;
  int action_dim = 2;
  int warm_steps = 3;
  bool double_precision = false;  // trace the double agents (the reference then checks in float64)
  std::uint64_t batch_seed = 1;   // the random batches' stream (the agent's is config.seed)
};

// Builds the agent `config` describes, runs warm_steps + 1 steps on random batches (observations
// N(0, 1), actions U(-0.95, 0.95), rewards N(0, 1), a quarter of the masks 0), and writes the
// last step's trace to `path` atomically (.npz). `summary`, when not null, gets a one-line
// description. Errors: an invalid config or dims, a non-finite step, an unwritable path.
Status WriteStepTrace(const RunConfig& config, const StepTraceOptions& options,
                      const std::string& path, std::string* summary = nullptr);

}  // namespace dfc::learner
