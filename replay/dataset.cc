#include "replay/dataset.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace dfc::replay {
namespace {

Status CheckColumn(const Dataset& d, const char* name, const std::vector<float>& column,
                   int width) {
  const std::int64_t rows = d.size();
  if (static_cast<std::int64_t>(column.size()) != rows * width) {
    std::ostringstream msg;
    msg << d.source << ": column '" << name << "' has " << column.size() << " values, expected "
        << rows << " rows x " << width << " = " << rows * width;
    return Status::Error(msg.str());
  }
  for (std::size_t i = 0; i < column.size(); ++i) {
    if (!std::isfinite(column[i])) {
      std::ostringstream msg;
      msg << d.source << ": column '" << name << "' has a non-finite value (" << column[i]
          << ") at row " << i / std::max(1, width) << "; the file is corrupt or was written with "
          << "NaN/Inf, fix or drop those rows before training";
      return Status::Error(msg.str());
    }
  }
  return Status::Ok();
}

}  // namespace

std::int64_t Dataset::episodes() const {
  std::int64_t count = 0;
  for (float t : terminals) count += t != 0.0f;
  if (!terminals.empty() && terminals.back() == 0.0f) ++count;
  return count;
}

Status Dataset::Validate() const {
  if (obs_dim <= 0 || action_dim <= 0) {
    return Status::Error(source + ": observation and action dims must be positive (got obs " +
                         std::to_string(obs_dim) + ", action " + std::to_string(action_dim) + ")");
  }
  DFC_RETURN_IF_ERROR(CheckColumn(*this, "observations", observations, obs_dim));
  DFC_RETURN_IF_ERROR(CheckColumn(*this, "actions", actions, action_dim));
  DFC_RETURN_IF_ERROR(CheckColumn(*this, "rewards", rewards, 1));
  DFC_RETURN_IF_ERROR(CheckColumn(*this, "next_observations", next_observations, obs_dim));
  DFC_RETURN_IF_ERROR(CheckColumn(*this, "masks", masks, 1));
  DFC_RETURN_IF_ERROR(CheckColumn(*this, "terminals", terminals, 1));
  if (qpos_dim > 0) DFC_RETURN_IF_ERROR(CheckColumn(*this, "qpos", qpos, qpos_dim));
  if (qvel_dim > 0) DFC_RETURN_IF_ERROR(CheckColumn(*this, "qvel", qvel, qvel_dim));
  return Status::Ok();
}

void Dataset::ClipActions() {
  for (float& a : actions) a = std::clamp(a, -kActionClip, kActionClip);
}

}  // namespace dfc::replay
