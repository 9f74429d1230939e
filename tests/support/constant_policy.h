// A 2-d policy that always pushes in one direction, for tests that roll out in a point maze.
// Thread-safety: none needed (no state changes after construction).
#pragma once

#include "actor/policy.h"

namespace dfc::testing {

class ConstantPolicy final : public actor::Policy {
 public:
  ConstantPolicy(float x, float y) : a_{x, y} {}
  int obs_dim() const override { return 2; }
  int action_dim() const override { return 2; }
  void Act(const float*, float* action, Rng&) override {
    action[0] = a_[0];
    action[1] = a_[1];
  }

 private:
  float a_[2];
};

}  // namespace dfc::testing
