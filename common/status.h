// Status and StatusOr<T>: how errors the world can cause (a bad file, a wrong config, a dead peer)
// travel back to the user. The message is the whole diagnosis: it names the thing (file, key,
// field), what was found, what was expected and, where there is one, the fix. Programmer errors are
// DFC_CHECKs instead (common/check.h).
#pragma once

#include <optional>
#include <string>
#include <utility>

#include "common/check.h"

namespace dfc {

class [[nodiscard]] Status {
 public:
  Status() = default;  // ok
  static Status Ok() { return Status(); }
  static Status Error(std::string message) { return Status(std::move(message)); }

  bool ok() const { return !message_.has_value(); }
  const std::string& message() const {
    static const std::string kOk = "ok";
    return message_ ? *message_ : kOk;
  }
  // The same error with context in front: "reading FILE: <message>".
  Status WithContext(const std::string& context) const {
    return ok() ? *this : Status(context + ": " + *message_);
  }

 private:
  explicit Status(std::string message) : message_(std::move(message)) {}
  std::optional<std::string> message_;
};

template <typename T>
class [[nodiscard]] StatusOr {
 public:
  StatusOr(T value) : value_(std::move(value)) {}         // NOLINT: implicit, like absl::StatusOr
  StatusOr(Status status) : status_(std::move(status)) {  // NOLINT
    DFC_CHECK(!status_.ok()) << "StatusOr built from an ok Status without a value";
  }

  bool ok() const { return status_.ok(); }
  const Status& status() const { return status_; }
  T& value() & {
    DFC_CHECK(ok()) << status_.message();
    return *value_;
  }
  const T& value() const& {
    DFC_CHECK(ok()) << status_.message();
    return *value_;
  }
  T&& value() && {
    DFC_CHECK(ok()) << status_.message();
    return std::move(*value_);
  }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

 private:
  Status status_;
  std::optional<T> value_;
};

// Returns from the enclosing function when `expr` (a Status) is an error.
#define DFC_RETURN_IF_ERROR(expr)              \
  do {                                         \
    ::dfc::Status dfc_status_ = (expr);        \
    if (!dfc_status_.ok()) return dfc_status_; \
  } while (false)

// Declares or assigns `lhs` from `expr` (a StatusOr<T>), or returns its error from the enclosing
// function:
//   DFC_ASSIGN_OR_RETURN(auto table, ReadCsvTable(path));   // table is the T, moved out
// `expr` may hold commas (template arguments); `lhs` may not (use auto).
#define DFC_ASSIGN_OR_RETURN(lhs, ...) \
  DFC_ASSIGN_OR_RETURN_IMPL_(DFC_STATUS_CONCAT_(dfc_statusor_, __LINE__), lhs, __VA_ARGS__)
#define DFC_ASSIGN_OR_RETURN_IMPL_(tmp, lhs, ...) \
  auto tmp = (__VA_ARGS__);                       \
  if (!tmp.ok()) return tmp.status();             \
  lhs = std::move(tmp).value()

// The same two, with context in front of the error (Status::WithContext): the context is any
// expression that makes a std::string, evaluated only when there is an error.
//   DFC_RETURN_IF_ERROR_CTX(WriteFileAtomically(path, bytes), "writing " + path);
//   DFC_ASSIGN_OR_RETURN_CTX(auto table, ReadCsvTable(path), "reading " + path);
#define DFC_RETURN_IF_ERROR_CTX(expr, context)                      \
  do {                                                              \
    ::dfc::Status dfc_status_ = (expr);                             \
    if (!dfc_status_.ok()) return dfc_status_.WithContext(context); \
  } while (false)
#define DFC_ASSIGN_OR_RETURN_CTX(lhs, expr, context) \
  DFC_ASSIGN_OR_RETURN_CTX_IMPL_(DFC_STATUS_CONCAT_(dfc_statusor_, __LINE__), lhs, expr, context)
#define DFC_ASSIGN_OR_RETURN_CTX_IMPL_(tmp, lhs, expr, context) \
  auto tmp = (expr);                                            \
  if (!tmp.ok()) return tmp.status().WithContext(context);      \
  lhs = std::move(tmp).value()
#define DFC_STATUS_CONCAT_(a, b) DFC_STATUS_CONCAT_INNER_(a, b)
#define DFC_STATUS_CONCAT_INNER_(a, b) a##b

}  // namespace dfc
