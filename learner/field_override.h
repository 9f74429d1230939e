// The generic `--set path=value` engine: one assignment applied to any protobuf message through
// reflection, with the value parsed for the field's type and errors that name the field, the
// value and what it takes (with the nearest field names for a typo). learner/config.h's
// ApplyOverride is this on a RunConfig; nothing here knows RunConfig's fields.
//
// Stateless free functions on a message the caller owns; safe to call concurrently on different
// messages.
#pragma once

#include <string>

#include "common/status.h"

namespace google::protobuf {
class Message;
}

namespace dfc::learner {

// Applies one assignment "path=value" to `msg`:
//   - path is dotted through singular message fields from `msg` ("agent.alpha"), or a bare field
//     name ("alpha") found in `msg` first, then in its sub-messages, when exactly one shallowest
//     match exists.
//   - value is parsed for the field's type: integers (range-checked), double / float (finite),
//     bool (true/false/1/0), string (as written), enum (value name or number); repeated fields
//     take a comma list that replaces the whole list, and an empty value clears it.
// Errors (`msg` unchanged): no '=', unknown or ambiguous field, a message field as the target, a
// value that does not parse as the field's type.
Status ApplyFieldAssignment(google::protobuf::Message* msg, const std::string& assignment);

}  // namespace dfc::learner
