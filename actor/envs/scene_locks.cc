#include "actor/envs/scene_locks.h"

#include "actor/envs/manip_objects_mjcf.h"
#include "common/check.h"

namespace dfc::actor {

PrivateModel CopyModel(const mjModel* model) {
  mjModel* copy = mj_copyModel(nullptr, model);
  DFC_CHECK(copy != nullptr) << "mj_copyModel failed (out of memory)";
  return PrivateModel(copy, [](mjModel* m) { mj_deleteModel(m); });
}

StatusOr<SceneLocks> SceneLocks::Find(const mjModel* model) {
  const int drawer = mj_name2id(model, mjOBJ_JOINT, kDrawerJoint);
  const int window = mj_name2id(model, mjOBJ_JOINT, kWindowJoint);
  if (drawer < 0 || window < 0) {
    return Status::Error(std::string("scene model: no joint '") +
                         (drawer < 0 ? kDrawerJoint : kWindowJoint) +
                         "'; build it with SceneObjectsMjcf (actor/envs/manip_objects_mjcf.h)");
  }
  return SceneLocks(model->jnt_dofadr[drawer], model->jnt_dofadr[window]);
}

void SceneLocks::Apply(const std::int64_t* button_states, mjModel* model) const {
  model->dof_damping[drawer_dof_] = LockDamping(button_states[0]);
  model->dof_damping[window_dof_] = LockDamping(button_states[1]);
}

}  // namespace dfc::actor
