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

ColumnDims Dataset::Dims() const {
  auto width = [](int w) { return static_cast<std::size_t>(std::max(0, w)); };
  return {.obs = width(obs_dim),
          .action = width(action_dim),
          .qpos = width(qpos_dim),
          .qvel = width(qvel_dim)};
}

Status Dataset::Validate() const {
  if (obs_dim <= 0 || action_dim <= 0) {
    return Status::Error(source + ": observation and action dims must be positive (got obs " +
                         std::to_string(obs_dim) + ", action " + std::to_string(action_dim) + ")");
  }
  const ColumnDims dims = Dims();
#define DFC_CHECK_COLUMN(name, width)                                                   \
  if (dims.width > 0) {                                                                 \
    DFC_RETURN_IF_ERROR(CheckColumn(*this, #name, name, static_cast<int>(dims.width))); \
  }
  DFC_STORED_COLUMNS(DFC_CHECK_COLUMN)
#undef DFC_CHECK_COLUMN
  return Status::Ok();
}

void Dataset::ClipActions() {
  for (float& a : actions) a = std::clamp(a, -kActionClip, kActionClip);
}

}  // namespace dfc::replay
