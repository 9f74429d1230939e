#include "common/dds/entity.h"

namespace dfc::dds {

void Entity::Reset() {
  // Deleting an entity whose parent was deleted first returns BAD_PARAMETER: nothing left to do.
  if (handle_ > 0) dds_delete(handle_);
  handle_ = 0;
}

Status ReturnCodeError(const std::string& what, dds_return_t rc) {
  return Status::Error(what + ": " + dds_strretcode(rc) + " (Cyclone DDS return code " +
                       std::to_string(rc) + ")");
}

StatusOr<Entity> Created(const std::string& what, dds_entity_t handle) {
  if (handle < 0) return ReturnCodeError(what, handle);
  return Entity(handle);
}

}  // namespace dfc::dds
