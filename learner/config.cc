#include "learner/config.h"

#include <fcntl.h>
#include <google/protobuf/descriptor.h>
#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/message.h>
#include <google/protobuf/text_format.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <string_view>

#include "common/atomic_file.h"

namespace dfc::learner {
namespace {

namespace pb = google::protobuf;

std::string Trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos) return "";
  const auto last = s.find_last_not_of(" \t\r\n");
  return std::string(s.substr(first, last - first + 1));
}

std::vector<std::string> Split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::string::size_type start = 0;
  while (true) {
    const auto end = s.find(sep, start);
    parts.push_back(s.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) return parts;
    start = end + 1;
  }
}

std::string Join(const std::vector<std::string>& parts, const std::string& sep) {
  std::string out;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (i > 0) out += sep;
    out += parts[i];
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Every field explicit.

void SetAllFieldsExplicitly(pb::Message* msg) {
  const pb::Descriptor* desc = msg->GetDescriptor();
  const pb::Reflection* refl = msg->GetReflection();
  for (int i = 0; i < desc->field_count(); ++i) {
    const pb::FieldDescriptor* f = desc->field(i);
    if (f->is_repeated()) {
      if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE) {
        for (int j = 0; j < refl->FieldSize(*msg, f); ++j) {
          SetAllFieldsExplicitly(refl->MutableRepeatedMessage(msg, f, j));
        }
      }
      continue;
    }
    // Get* on an unset field returns its default; Set* of that value marks it present.
    switch (f->cpp_type()) {
      case pb::FieldDescriptor::CPPTYPE_INT32:
        refl->SetInt32(msg, f, refl->GetInt32(*msg, f));
        break;
      case pb::FieldDescriptor::CPPTYPE_INT64:
        refl->SetInt64(msg, f, refl->GetInt64(*msg, f));
        break;
      case pb::FieldDescriptor::CPPTYPE_UINT32:
        refl->SetUInt32(msg, f, refl->GetUInt32(*msg, f));
        break;
      case pb::FieldDescriptor::CPPTYPE_UINT64:
        refl->SetUInt64(msg, f, refl->GetUInt64(*msg, f));
        break;
      case pb::FieldDescriptor::CPPTYPE_DOUBLE:
        refl->SetDouble(msg, f, refl->GetDouble(*msg, f));
        break;
      case pb::FieldDescriptor::CPPTYPE_FLOAT:
        refl->SetFloat(msg, f, refl->GetFloat(*msg, f));
        break;
      case pb::FieldDescriptor::CPPTYPE_BOOL:
        refl->SetBool(msg, f, refl->GetBool(*msg, f));
        break;
      case pb::FieldDescriptor::CPPTYPE_ENUM:
        refl->SetEnumValue(msg, f, refl->GetEnumValue(*msg, f));
        break;
      case pb::FieldDescriptor::CPPTYPE_STRING:
        refl->SetString(msg, f, refl->GetString(*msg, f));
        break;
      case pb::FieldDescriptor::CPPTYPE_MESSAGE:
        SetAllFieldsExplicitly(refl->MutableMessage(msg, f));
        break;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Text parsing.

// Collects the parser's complaints as "source:line:column: message" (1-based; the tokenizer
// counts from 0).
class CollectErrors : public pb::io::ErrorCollector {
 public:
  explicit CollectErrors(std::string source) : source_(std::move(source)) {}
  void AddError(int line, pb::io::ColumnNumber column, const std::string& message) override {
    errors_.push_back(Where(line, column) + message);
  }
  void AddWarning(int line, pb::io::ColumnNumber column, const std::string& message) override {
    warnings_.push_back(Where(line, column) + "warning: " + message);
  }
  std::string Report() const {
    std::vector<std::string> all = errors_;
    all.insert(all.end(), warnings_.begin(), warnings_.end());
    return Join(all, "; ");
  }

 private:
  std::string Where(int line, pb::io::ColumnNumber column) const {
    // line -1: an error about the whole input (e.g. a missing required field), no position.
    if (line < 0) return source_ + ": ";
    return source_ + ":" + std::to_string(line + 1) + ":" + std::to_string(column + 1) + ": ";
  }
  std::string source_;
  std::vector<std::string> errors_;
  std::vector<std::string> warnings_;
};

// ---------------------------------------------------------------------------------------------
// Overrides.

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
        return Status::Error("\"" + resolved.Name() + "\" is not a message, so \"" + path +
                             "\" names nothing");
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

// ---------------------------------------------------------------------------------------------
// Validation helpers: each returns an error naming the field, the value and the allowed range.

std::string Show(double v) { return DoubleText(v); }
std::string Show(std::int64_t v) { return std::to_string(v); }
std::string Show(std::int32_t v) { return std::to_string(v); }

template <typename T>
Status Positive(const std::string& field, T v) {
  if (v > 0) return Status::Ok();
  return Status::Error(field + " = " + Show(v) + ": must be > 0");
}

template <typename T>
Status NonNegative(const std::string& field, T v) {
  if (v >= 0) return Status::Ok();
  return Status::Error(field + " = " + Show(v) + ": must be >= 0");
}

// (0, 1], with NaN rejected (every comparison with NaN is false).
Status UnitInterval(const std::string& field, double v) {
  if (v > 0 && v <= 1) return Status::Ok();
  return Status::Error(field + " = " + Show(v) + ": must be in (0, 1]");
}

Status OneOf(const std::string& field, const std::string& v,
             const std::vector<std::string>& allowed) {
  if (std::find(allowed.begin(), allowed.end(), v) != allowed.end()) return Status::Ok();
  return Status::Error(field + " = \"" + v + "\": must be one of " + Join(allowed, ", "));
}

Status Finite(const std::string& field, double v) {
  if (std::isfinite(v)) return Status::Ok();
  return Status::Error(field + " = " + Show(v) + ": must be a finite number");
}

}  // namespace

std::string DoubleText(double v) {
  char buf[64];
  // general: %g-style layout (0.0001, 1e-05) with the shortest round-trip digits.
  const auto result = std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::general);
  return std::string(buf, result.ptr);
}

std::vector<int> HiddenDims(const AgentConfig& cfg) {
  if (cfg.hidden_dims_size() == 0) {
    return std::vector<int>(std::begin(kDefaultHiddenDims), std::end(kDefaultHiddenDims));
  }
  return std::vector<int>(cfg.hidden_dims().begin(), cfg.hidden_dims().end());
}

RunConfig MakeExplicit(const RunConfig& cfg) {
  RunConfig out = cfg;
  SetAllFieldsExplicitly(&out);
  if (out.agent().hidden_dims_size() == 0) {
    for (int d : kDefaultHiddenDims) out.mutable_agent()->add_hidden_dims(d);
  }
  return out;
}

RunConfig DefaultRunConfig() { return MakeExplicit(RunConfig()); }

StatusOr<RunConfig> ParseRunConfigText(const std::string& text, const std::string& source) {
  RunConfig cfg;
  CollectErrors errors(source);
  pb::TextFormat::Parser parser;
  parser.RecordErrorsTo(&errors);
  if (!parser.ParseFromString(text, &cfg)) {
    const std::string report = errors.Report();
    return Status::Error(report.empty() ? source + ": not a valid dfc.learner.RunConfig text"
                                        : report);
  }
  return cfg;
}

StatusOr<RunConfig> LoadRunConfigFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return Status::Error("cannot open config file " + path + ": " + std::strerror(errno));
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return Status::Error("cannot read config file " + path);
  return ParseRunConfigText(text.str(), path);
}

Status ApplyFieldAssignment(pb::Message* msg, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos) {
    return Status::Error("override \"" + assignment +
                         "\" has no '=': write field=value, e.g. agent.alpha=3");
  }
  const std::string path = Trim(assignment.substr(0, eq));
  const std::string value = assignment.substr(eq + 1);
  StatusOr<FieldPath> resolved = ResolvePath(msg->GetDescriptor(), path);
  if (!resolved.ok()) return resolved.status().WithContext("override \"" + assignment + "\"");

  // Work on a copy of the innermost message so a bad list element leaves `msg` unchanged.
  pb::Message* target = msg;
  for (std::size_t i = 0; i + 1 < resolved->steps.size(); ++i) {
    target = target->GetReflection()->MutableMessage(target, resolved->steps[i]);
  }
  std::unique_ptr<pb::Message> scratch(target->New());
  scratch->CopyFrom(*target);
  const pb::FieldDescriptor* leaf = resolved->steps.back();
  const std::string name = resolved->Name();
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

Status ApplyOverride(RunConfig* cfg, const std::string& assignment) {
  return ApplyFieldAssignment(cfg, assignment);
}

Status Validate(const RunConfig& cfg) {
  const AgentConfig& a = cfg.agent();
  DFC_RETURN_IF_ERROR(OneOf("agent.agent", a.agent(), {"fql", "dfc", "fc", "dc", "sac"}));
  for (int i = 0; i < a.hidden_dims_size(); ++i) {
    DFC_RETURN_IF_ERROR(Positive("agent.hidden_dims[" + std::to_string(i) + "]", a.hidden_dims(i)));
  }
  for (const auto& [field, v] : std::vector<std::pair<std::string, double>>{
           {"agent.discount", a.discount()}, {"agent.target_tau", a.target_tau()}}) {
    DFC_RETURN_IF_ERROR(UnitInterval(field, v));
  }
  DFC_RETURN_IF_ERROR(Finite("agent.alpha", a.alpha()));
  DFC_RETURN_IF_ERROR(NonNegative("agent.alpha", a.alpha()));
  DFC_RETURN_IF_ERROR(Positive("agent.flow_steps", a.flow_steps()));
  DFC_RETURN_IF_ERROR(OneOf("agent.q_agg", a.q_agg(), {"mean", "min"}));
  // (sac takes the minimum over its twins whatever q_agg says: OGBench's min_q.)
  if (a.q_agg() == "min" && a.agent() != "fql" && a.agent() != "sac") {
    return Status::Error("agent.q_agg = min with agent " + a.agent() +
                         ": q_agg is FQL's aggregation over its critic ensemble, and " + a.agent() +
                         " has a single critic, so there is no minimum to take; set q_agg=mean "
                         "(the task presets already do for " +
                         a.agent() + "), or agent=fql");
  }
  DFC_RETURN_IF_ERROR(Positive("agent.num_critics", a.num_critics()));
  for (const auto& [field, v] :
       std::vector<std::pair<std::string, double>>{{"agent.actor_lr", a.actor_lr()},
                                                   {"agent.critic_lr", a.critic_lr()},
                                                   {"agent.flow_critic_lr", a.flow_critic_lr()},
                                                   {"agent.huber_kappa", a.huber_kappa()}}) {
    DFC_RETURN_IF_ERROR(Finite(field, v));
    DFC_RETURN_IF_ERROR(Positive(field, v));
  }
  DFC_RETURN_IF_ERROR(Positive("agent.num_return_samples", a.num_return_samples()));
  DFC_RETURN_IF_ERROR(OneOf("agent.main_critic", a.main_critic(), {"noise", "quantile_head"}));
  DFC_RETURN_IF_ERROR(
      OneOf("agent.return_ode_matmul", a.return_ode_matmul(), {"strassen", "classic"}));
  DFC_RETURN_IF_ERROR(Finite("agent.exploration_noise", a.exploration_noise()));
  if (a.exploration_noise() < 0 && a.exploration_noise() != -1) {
    return Status::Error("agent.exploration_noise = " + Show(a.exploration_noise()) +
                         ": must be >= 0 (the noise std), or -1 for the agent's default (0 for "
                         "fql and sac, 0.3 for dfc, fc and dc)");
  }
  DFC_RETURN_IF_ERROR(Positive("agent.batch_size", a.batch_size()));

  DFC_RETURN_IF_ERROR(Positive("steps", cfg.steps()));
  DFC_RETURN_IF_ERROR(NonNegative("o2o_offline_steps", cfg.o2o_offline_steps()));
  DFC_RETURN_IF_ERROR(NonNegative("online_steps", cfg.online_steps()));
  DFC_RETURN_IF_ERROR(Finite("o2o_alpha", cfg.o2o_alpha()));
  DFC_RETURN_IF_ERROR(NonNegative("o2o_alpha", cfg.o2o_alpha()));
  if (cfg.online_warmup() < 0 && cfg.online_warmup() != -1) {
    return Status::Error("online_warmup = " + std::to_string(cfg.online_warmup()) +
                         ": must be >= 0 (transitions before the first online step), or -1 for "
                         "the default (10000 without offline data, else 1)");
  }
  DFC_RETURN_IF_ERROR(NonNegative("threads", cfg.threads()));
  DFC_RETURN_IF_ERROR(NonNegative("log_every", cfg.log_every()));
  DFC_RETURN_IF_ERROR(NonNegative("checkpoint_every", cfg.checkpoint_every()));
  DFC_RETURN_IF_ERROR(NonNegative("eval_every", cfg.eval_every()));
  DFC_RETURN_IF_ERROR(NonNegative("eval_episodes", cfg.eval_episodes()));
  return Status::Ok();
}

std::string ToText(const RunConfig& cfg) {
  std::string text;
  pb::TextFormat::Printer printer;
  // One line per list ("hidden_dims: [512, 512, 512, 512]") reads better than one per element.
  printer.SetUseShortRepeatedPrimitives(true);
  DFC_CHECK(printer.PrintToString(MakeExplicit(cfg), &text)) << "text format printing failed";
  return text;
}

Status WriteRunConfigFile(const RunConfig& cfg, const std::string& path) {
  const std::string text =
      "# dfc effective run configuration (dfc.learner.RunConfig, learner/config.proto)\n" +
      ToText(cfg);
  DFC_RETURN_IF_ERROR_CTX(WriteFileAtomically(path, text), "writing config " + path);
  return Status::Ok();
}

}  // namespace dfc::learner
