// Policy: what an actor, an evaluation or a benchmark asks for an action. Implementations own
// their weights and buffers; Act allocates nothing.
//
// Thread-safety: none per instance (Act uses the instance's buffers); one per thread.
#pragma once

#include "common/rng.h"

namespace dfc::actor {

class Policy {
 public:
  virtual ~Policy() = default;
  virtual int obs_dim() const = 0;
  virtual int action_dim() const = 0;
  // One action in [-1, 1]^action_dim for one observation; `rng` gives the policy's noise.
  virtual void Act(const float* obs, float* action, Rng& rng) = 0;
};

}  // namespace dfc::actor
