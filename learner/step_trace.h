// WriteStepTrace: one gradient step of an agent, written out whole for an independent reference
// (tests/reference/step_reference.py) to recompute: the parameters of every network (targets and
// Adam moments included) before the step, the batch, the step's random draws, its losses, the
// gradients before Adam and the parameters after the update. The format is specified in
// tests/reference/README.md.
//
// The traced step comes after `warm_steps` ordinary steps on random batches (the Adam moments and
// step counts then are non-zero) and a perturbation of the target networks (perturb_targets), so
// that the reference can tell a target network from an online one and one step count from
// another.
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
  // Std of Gaussian noise added to every target network's parameters after the warm-up, so that
  // a target and its online network give clearly different outputs (a few EMA steps at tau 0.005
  // leave them within 1e-4 of each other, too close to tell apart at float32 tolerances).
  double perturb_targets = 0.02;
  std::uint64_t batch_seed = 1;  // the random batches' stream (the agent's is config.seed)
};

// Builds the agent `config` describes (one the reference covers: kAgentKinds' no_reference says
// why the others, SAC, are refused), runs warm_steps + 1 steps on random batches (observations
// N(0, 4^2), actions U(-0.95, 0.95), rewards N(0, 1), a quarter of the masks 0), and writes the
// last step's trace to `path` atomically (.npz). `summary`, when not null, gets a one-line
// description. Errors: an invalid config or dims, a non-finite step, an unwritable path.
Status WriteStepTrace(const RunConfig& config, const StepTraceOptions& options,
                      const std::string& path, std::string* summary = nullptr);

}  // namespace dfc::learner
