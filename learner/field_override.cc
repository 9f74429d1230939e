#include "learner/field_override.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

#include "common/text.h"

namespace dfc::learner {
namespace {

namespace pb = google::protobuf;

std::size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// Up to three of `candidates` close to `name` (edit distance at most a third of the name, at
// least 2), closest first, as `"x", "y"`; empty when none is close.
std::string NearestNames(const std::string& name, const std::vector<std::string>& candidates) {
  const std::size_t limit = std::max<std::size_t>(2, name.size() / 3);
  std::vector<std::pair<std::size_t, std::string>> scored;
  for (const std::string& c : candidates) {
    // Compare the last path component too, so "alpah" finds "agent.alpha".
    const auto dot = c.rfind('.');
    std::size_t d = EditDistance(name, c);
    if (dot != std::string::npos) d = std::min(d, EditDistance(name, c.substr(dot + 1)));
    if (d <= limit) scored.emplace_back(d, c);
  }
  std::stable_sort(scored.begin(), scored.end(),
                   [](const auto& x, const auto& y) { return x.first < y.first; });
  std::vector<std::string> quoted;
  for (std::size_t i = 0; i < scored.size() && i < 3; ++i) {
    quoted.push_back("\"" + scored[i].second + "\"");
  }
  return Join(quoted, ", ");
}

std::vector<std::string> FieldNames(const pb::Descriptor* desc) {
  std::vector<std::string> names;
  for (int i = 0; i < desc->field_count(); ++i) names.push_back(desc->field(i)->name());
  return names;
}

bool IsSingularMessage(const pb::FieldDescriptor* f) {
  return f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE && !f->is_repeated();
}

// A settable (non-message) field somewhere below a message, by dotted path from that message.
struct FieldPath {
  std::vector<const pb::FieldDescriptor*> steps;  // singular message fields, then the leaf
  std::string Name() const {
    std::vector<std::string> names;
    for (const auto* f : steps) names.push_back(f->name());
    return Join(names, ".");
  }
};

// Every settable field below `desc` as a dotted path, breadth first (shallow paths first).
std::vector<FieldPath> AllLeafPaths(const pb::Descriptor* desc) {
  std::vector<FieldPath> leaves;
  std::vector<FieldPath> frontier = {FieldPath{}};
  // Depth bound: a recursive schema must not loop; 8 levels is far deeper than any config.
  for (int depth = 0; depth < 8 && !frontier.empty(); ++depth) {
    std::vector<FieldPath> next;
    for (const FieldPath& p : frontier) {
      const pb::Descriptor* d = p.steps.empty() ? desc : p.steps.back()->message_type();
      for (int i = 0; i < d->field_count(); ++i) {
        FieldPath child = p;
        child.steps.push_back(d->field(i));
        (IsSingularMessage(d->field(i)) ? next : leaves).push_back(child);
      }
    }
    frontier = std::move(next);
  }
  return leaves;
}

// Resolves a dotted path strictly from the root, or a bare name by search (header comment).
StatusOr<FieldPath> ResolvePath(const pb::Descriptor* root, const std::string& path) {
  if (path.empty()) return Status::Error("empty field name before '='");
  const std::vector<std::string> parts = Split(path, '.');
  if (parts.size() > 1) {
    FieldPath resolved;
    const pb::Descriptor* d = root;
    for (std::size_t i = 0; i < parts.size(); ++i) {
      const pb::FieldDescriptor* f = d->FindFieldByName(parts[i]);
      const std::string prefix = resolved.steps.empty() ? "" : resolved.Name() + ".";
      if (f == nullptr) {
        const std::string near = NearestNames(parts[i], FieldNames(d));
        return Status::Error("unknown field \"" + prefix + parts[i] + "\": " + d->full_name() +
                             " has no field \"" + parts[i] + "\"" +
                             (near.empty() ? "" : " (did you mean " + near + "?)") +
                             "; its fields: " + Join(FieldNames(d), ", "));
      }
      resolved.steps.push_back(f);
      const bool last = i + 1 == parts.size();
      if (!last && !IsSingularMessage(f)) {
        // (appended, not "\"" + ...: GCC 12 warns -Wrestrict falsely on that form here)
        std::string message = "\"";
        message.append(resolved.Name()).append("\" is not a message, so \"");
        return Status::Error(message.append(path).append("\" names nothing"));
      }
      if (last && IsSingularMessage(f)) {
        return Status::Error(
            "\"" + path + "\" is a message (" + f->message_type()->full_name() +
            "); set one of its fields: " + Join(FieldNames(f->message_type()), ", "));
      }
      if (!last) d = f->message_type();
    }
    return resolved;
  }

  // Bare name: the shallowest settable fields of that name; ambiguous when several.
  const std::vector<FieldPath> leaves = AllLeafPaths(root);
  std::vector<FieldPath> matches;
  for (const FieldPath& p : leaves) {
    if (p.steps.back()->name() != path) continue;
    if (!matches.empty() && matches.front().steps.size() < p.steps.size()) break;
    matches.push_back(p);
  }
  if (matches.size() == 1) return matches.front();
  if (matches.size() > 1) {
    std::vector<std::string> names;
    for (const FieldPath& p : matches) names.push_back(p.Name());
    return Status::Error("field name \"" + path + "\" is ambiguous: it could be " +
                         Join(names, " or ") + "; write the dotted path");
  }
  if (const pb::FieldDescriptor* f = root->FindFieldByName(path); f != nullptr) {
    return Status::Error("\"" + path + "\" is a message (" + f->message_type()->full_name() +
                         "); set one of its fields: " + Join(FieldNames(f->message_type()), ", "));
  }
  std::vector<std::string> names;
  for (const FieldPath& p : leaves) names.push_back(p.Name());
  const std::string near = NearestNames(path, names);
  return Status::Error("unknown field \"" + path + "\"" +
                       (near.empty() ? "" : " (did you mean " + near + "?)") + "; " +
                       root->full_name() + " fields: " + Join(names, ", "));
}

// Parses one scalar of `f`'s type from `text` and stores it (appending when `f` is repeated).
Status SetScalar(pb::Message* msg, const pb::FieldDescriptor* f, const std::string& raw,
                 const std::string& field_name) {
  const pb::Reflection* refl = msg->GetReflection();
  const bool repeated = f->is_repeated();
  // Strings are taken as written; every other type ignores surrounding blanks.
  const std::string text = f->cpp_type() == pb::FieldDescriptor::CPPTYPE_STRING ? raw : Trim(raw);
  auto bad = [&](const std::string& expected) {
    return Status::Error("bad value \"" + text + "\" for " + field_name + " (" + f->type_name() +
                         "): expected " + expected);
  };

  switch (f->cpp_type()) {
    case pb::FieldDescriptor::CPPTYPE_INT32:
    case pb::FieldDescriptor::CPPTYPE_INT64: {
      const bool is32 = f->cpp_type() == pb::FieldDescriptor::CPPTYPE_INT32;
      const long long lo = is32 ? std::numeric_limits<std::int32_t>::min()
                                : std::numeric_limits<std::int64_t>::min();
      const long long hi = is32 ? std::numeric_limits<std::int32_t>::max()
                                : std::numeric_limits<std::int64_t>::max();
      const std::string range =
          "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
      if (text.empty()) return bad(range);
      errno = 0;
      char* end = nullptr;
      const long long v = std::strtoll(text.c_str(), &end, 10);
      if (*end != '\0' || errno == ERANGE || v < lo || v > hi) return bad(range);
      if (is32) {
        repeated ? refl->AddInt32(msg, f, static_cast<std::int32_t>(v))
                 : refl->SetInt32(msg, f, static_cast<std::int32_t>(v));
      } else {
        repeated ? refl->AddInt64(msg, f, v) : refl->SetInt64(msg, f, v);
      }
      return Status::Ok();
    }
    case pb::FieldDescriptor::CPPTYPE_UINT32:
    case pb::FieldDescriptor::CPPTYPE_UINT64: {
      const bool is32 = f->cpp_type() == pb::FieldDescriptor::CPPTYPE_UINT32;
      const unsigned long long hi = is32 ? std::numeric_limits<std::uint32_t>::max()
                                         : std::numeric_limits<std::uint64_t>::max();
      const std::string range = "an integer in [0, " + std::to_string(hi) + "]";
      // strtoull accepts "-1" and wraps it; a sign is never a valid unsigned value here.
      if (text.empty() || text[0] == '-' || text[0] == '+') return bad(range);
      errno = 0;
      char* end = nullptr;
      const unsigned long long v = std::strtoull(text.c_str(), &end, 10);
      if (*end != '\0' || errno == ERANGE || v > hi) return bad(range);
      if (is32) {
        repeated ? refl->AddUInt32(msg, f, static_cast<std::uint32_t>(v))
                 : refl->SetUInt32(msg, f, static_cast<std::uint32_t>(v));
      } else {
        repeated ? refl->AddUInt64(msg, f, v) : refl->SetUInt64(msg, f, v);
      }
      return Status::Ok();
    }
    case pb::FieldDescriptor::CPPTYPE_DOUBLE:
    case pb::FieldDescriptor::CPPTYPE_FLOAT: {
      const bool is_float = f->cpp_type() == pb::FieldDescriptor::CPPTYPE_FLOAT;
      if (text.empty()) return bad("a finite number");
      errno = 0;
      char* end = nullptr;
      const double v = std::strtod(text.c_str(), &end);
      // Non-finite values are never a sensible hyperparameter and poison every comparison.
      if (*end != '\0' || !std::isfinite(v)) return bad("a finite number");
      if (is_float) {
        if (std::fabs(v) > std::numeric_limits<float>::max()) {
          return bad("a finite number within float range");
        }
        repeated ? refl->AddFloat(msg, f, static_cast<float>(v))
                 : refl->SetFloat(msg, f, static_cast<float>(v));
      } else {
        repeated ? refl->AddDouble(msg, f, v) : refl->SetDouble(msg, f, v);
      }
      return Status::Ok();
    }
    case pb::FieldDescriptor::CPPTYPE_BOOL: {
      bool v = false;
      if (text == "true" || text == "1") {
        v = true;
      } else if (text == "false" || text == "0") {
        v = false;
      } else {
        return bad("true, false, 1 or 0");
      }
      repeated ? refl->AddBool(msg, f, v) : refl->SetBool(msg, f, v);
      return Status::Ok();
    }
    case pb::FieldDescriptor::CPPTYPE_ENUM: {
      const pb::EnumDescriptor* e = f->enum_type();
      const pb::EnumValueDescriptor* value = e->FindValueByName(text);
      if (value == nullptr && !text.empty()) {
        char* end = nullptr;
        errno = 0;
        const long long n = std::strtoll(text.c_str(), &end, 10);
        if (*end == '\0' && errno == 0 && n >= std::numeric_limits<int>::min() &&
            n <= std::numeric_limits<int>::max()) {
          value = e->FindValueByNumber(static_cast<int>(n));
        }
      }
      if (value == nullptr) {
        std::vector<std::string> names;
        for (int i = 0; i < e->value_count(); ++i) names.push_back(e->value(i)->name());
        return bad("one of " + Join(names, ", ") + " (or its number)");
      }
      repeated ? refl->AddEnum(msg, f, value) : refl->SetEnum(msg, f, value);
      return Status::Ok();
    }
    case pb::FieldDescriptor::CPPTYPE_STRING:
      repeated ? refl->AddString(msg, f, text) : refl->SetString(msg, f, text);
      return Status::Ok();
    case pb::FieldDescriptor::CPPTYPE_MESSAGE:
      break;
  }
  return Status::Error(field_name + " is a message and takes no scalar value");
}

}  // namespace

Status ApplyFieldAssignment(pb::Message* msg, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos) {
    return Status::Error("override \"" + assignment +
                         "\" has no '=': write field=value, e.g. agent.alpha=3");
  }
  const std::string path = Trim(assignment.substr(0, eq));
  const std::string value = assignment.substr(eq + 1);
  DFC_ASSIGN_OR_RETURN_CTX(const FieldPath resolved, ResolvePath(msg->GetDescriptor(), path),
                           "override \"" + assignment + "\"");

  // Work on a copy of the innermost message so a bad list element leaves `msg` unchanged.
  pb::Message* target = msg;
  for (std::size_t i = 0; i + 1 < resolved.steps.size(); ++i) {
    target = target->GetReflection()->MutableMessage(target, resolved.steps[i]);
  }
  std::unique_ptr<pb::Message> scratch(target->New());
  scratch->CopyFrom(*target);
  const pb::FieldDescriptor* leaf = resolved.steps.back();
  const std::string name = resolved.Name();
  if (leaf->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE) {
    // Only repeated message fields get here (singular ones are path steps): no text builds one.
    return Status::Error("override \"" + assignment + "\": " + name +
                         " is a list of messages; --set takes scalar fields only (edit the "
                         "config file instead)");
  }
  if (leaf->is_repeated()) {
    scratch->GetReflection()->ClearField(scratch.get(), leaf);
    if (!Trim(value).empty()) {
      for (const std::string& element : Split(value, ',')) {
        DFC_RETURN_IF_ERROR(SetScalar(scratch.get(), leaf, element, name)
                                .WithContext("override \"" + assignment + "\""));
      }
    }
  } else {
    DFC_RETURN_IF_ERROR(
        SetScalar(scratch.get(), leaf, value, name).WithContext("override \"" + assignment + "\""));
  }
  target->CopyFrom(*scratch);
  return Status::Ok();
}

}  // namespace dfc::learner
