#include "common/episodes.h"

#include "common/check.h"

namespace dfc {

void OgbenchEpisodes::Append(const float* observation, const float* action, const float* step_qpos,
                             const float* step_qvel, bool last_of_episode) {
  DFC_CHECK(observation != nullptr && action != nullptr) << "Append: null observation or action";
  DFC_CHECK(qpos_dim == 0 || step_qpos != nullptr) << "Append: qpos_dim > 0 needs qpos";
  DFC_CHECK(qvel_dim == 0 || step_qvel != nullptr) << "Append: qvel_dim > 0 needs qvel";
  observations.insert(observations.end(), observation, observation + obs_dim);
  actions.insert(actions.end(), action, action + action_dim);
  if (qpos_dim > 0) qpos.insert(qpos.end(), step_qpos, step_qpos + qpos_dim);
  if (qvel_dim > 0) qvel.insert(qvel.end(), step_qvel, step_qvel + qvel_dim);
  terminals.push_back(last_of_episode ? 1 : 0);
}

void OgbenchEpisodes::AppendButtonStates(const int* states) {
  DFC_CHECK(buttons > 0 && states != nullptr) << "AppendButtonStates: set buttons, pass states";
  for (int i = 0; i < buttons; ++i) {
    DFC_CHECK(states[i] == 0 || states[i] == 1)
        << "AppendButtonStates: button " << i << " is " << states[i] << ", not 0 or 1";
    button_states.push_back(states[i]);
  }
}

}  // namespace dfc
