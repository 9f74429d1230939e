// The scene's locks (OGBench's scene, docs/tasks.md, "The manipulation objects"): while button 0
// is in state 0 the drawer is locked, while button 1 is in state 0 the window is; a lock is the
// slide joint's damping raised from 2 to 1e6 (OGBench's value: 1e7 made the cube unstable).
//
// Damping is a model parameter, and an env's mjModel is shared read-only by every env of its task
// (actor/envs/mujoco_model.h). The scene env therefore steps a private copy of the model
// (PrivateModel) and SceneLocks writes that copy's dof_damping: exactly OGBench's mechanism, so
// the implicit integrator treats the lock's damping implicitly as upstream's does. (An applied
// force -1e6 q' would be explicit, unstable at dt 0.002; other model variants would need the
// env's model pointer swapped under the base class.) The copy is made once, when the env is
// built; Apply writes two doubles.
//
// Thread-safety: SceneLocks is immutable after construction; Apply writes the model it is given,
// which must be the caller's own.
#pragma once

#include <mujoco/mujoco.h>

#include <cstdint>
#include <memory>

#include "common/status.h"

namespace dfc::actor {

inline constexpr double kLockedDamping = 1e6;
inline constexpr double kUnlockedDamping = 2.0;

// The damping of a slide whose lock button is in `state`.
inline double LockDamping(std::int64_t state) {
  return state == 0 ? kLockedDamping : kUnlockedDamping;
}

// An env's own mutable copy of a model, freed with mj_deleteModel.
using PrivateModel = std::unique_ptr<mjModel, void (*)(mjModel*)>;
PrivateModel CopyModel(const mjModel* model);

class SceneLocks {
 public:
  // Finds drawer_slide and window_slide in `model`; the error names the missing joint.
  static StatusOr<SceneLocks> Find(const mjModel* model);

  // Sets the drawer's and the window's damping from the two buttons' states (states[0] locks
  // the drawer, states[1] the window).
  void Apply(const std::int64_t* button_states, mjModel* model) const;

  int drawer_dof() const { return drawer_dof_; }
  int window_dof() const { return window_dof_; }

 private:
  SceneLocks(int drawer_dof, int window_dof) : drawer_dof_(drawer_dof), window_dof_(window_dof) {}
  int drawer_dof_;
  int window_dof_;
};

}  // namespace dfc::actor
