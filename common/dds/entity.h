// Owning handles over Cyclone DDS's C API: Entity closes a dds_entity_t (a domain, participant,
// topic, reader, writer, read condition or waitset) when it goes, and Qos frees a dds_qos_t. Both
// are move-only. ReturnCodeError turns a negative dds_return_t into a dfc::Status that names the
// call and carries Cyclone's own text (dds_strretcode).
//
// Deleting a Cyclone entity deletes its children too, so owners declare children after parents
// (members are destroyed in reverse order) and a child's handle is simply stale afterwards.
// Thread-safety: as Cyclone's API, which is thread-safe; one Entity object is not shared.
#pragma once

#include <dds/dds.h>

#include <memory>
#include <string>

#include "common/status.h"

namespace dfc::dds {

class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t handle) : handle_(handle) {}
  ~Entity() { Reset(); }
  Entity(Entity&& other) noexcept : handle_(other.handle_) { other.handle_ = 0; }
  Entity& operator=(Entity&& other) noexcept {
    if (this != &other) {
      Reset();
      handle_ = other.handle_;
      other.handle_ = 0;
    }
    return *this;
  }
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;

  dds_entity_t get() const { return handle_; }
  explicit operator bool() const { return handle_ > 0; }
  // Deletes the entity (and Cyclone deletes its children) now.
  void Reset();

 private:
  dds_entity_t handle_ = 0;  // > 0 when owned
};

struct QosDeleter {
  void operator()(dds_qos_t* qos) const { dds_delete_qos(qos); }
};
using Qos = std::unique_ptr<dds_qos_t, QosDeleter>;

// "<what>: <Cyclone's text for rc>". rc must be negative.
Status ReturnCodeError(const std::string& what, dds_return_t rc);

// An Entity for a handle a dds_create_* call returned, or the error it stands for.
StatusOr<Entity> Created(const std::string& what, dds_entity_t handle);

}  // namespace dfc::dds
