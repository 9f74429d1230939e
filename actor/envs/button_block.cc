#include "actor/envs/button_block.h"

#include <string>

#include "actor/envs/manip_objects_mjcf.h"
#include "common/check.h"

namespace dfc::actor {
namespace {

constexpr double kButtonObsScale = 120;

}  // namespace

ButtonBlock::ButtonBlock(const mjModel* model, const tasks::ManipLayout& layout)
    : buttons_(layout.buttons), qpos0_(layout.ButtonQpos(0)), qvel0_(layout.ButtonQvel(0)) {
  DFC_CHECK(buttons_ >= 1 && buttons_ <= kMaxButtons) << buttons_ << " buttons";
  for (int i = 0; i < buttons_; ++i) {
    const std::string site = kButtonTopSitePrefix + std::to_string(i);
    const std::string joint = kButtonJointPrefix + std::to_string(i);
    top_site_[i] = mj_name2id(model, mjOBJ_SITE, site.c_str());
    const int j = mj_name2id(model, mjOBJ_JOINT, joint.c_str());
    DFC_CHECK(top_site_[i] >= 0 && j >= 0) << "no " << site << " / " << joint << " in the model";
    DFC_CHECK(model->jnt_qposadr[j] == qpos0_ + i && model->jnt_dofadr[j] == qvel0_ + i)
        << joint << " is not where the layout " << layout.scene << " puts it";
  }
}

Vec3 ButtonBlock::Top(const mjData* d, int button) const {
  const double* p = d->site_xpos + 3 * top_site_[button];
  return {p[0], p[1], p[2]};
}

void ButtonBlock::WriteObs(const mjData* d, const std::int64_t* states, float* obs) const {
  for (int i = 0; i < buttons_; ++i) {
    float* o = obs + kButtonObsDim * i;
    o[0] = states[i] == 0 ? 1.0f : 0.0f;
    o[1] = states[i] == 0 ? 0.0f : 1.0f;
    o[2] = static_cast<float>(d->qpos[qpos0_ + i] * kButtonObsScale);
    o[3] = static_cast<float>(d->qvel[qvel0_ + i]);
  }
}

void ButtonBlock::FillInfo(const mjData* d, const std::int64_t* states, ManipInfo* info) const {
  info->buttons = buttons_;
  for (int i = 0; i < buttons_; ++i) {
    info->button_state[i] = static_cast<int>(states[i]);
    info->button_q[i] = d->qpos[qpos0_ + i];
    info->button_top[i] = Top(d, i);
  }
}

}  // namespace dfc::actor
