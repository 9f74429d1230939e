// Run configuration: loading and writing RunConfig text files (learner/config.proto), the
// `--set field=value` command-line overrides, validation, and the effective-config printout that
// a run records next to its checkpoints.
//
// Everything here is a free function on values the caller owns; there is no shared state, so all
// functions are safe to call concurrently on different messages.
//
// Typical use (the CLI): cfg = DefaultRunConfig() or LoadRunConfigFile(path); ApplyPreset (in
// learner/presets.h) for each --preset; ApplyOverride for each --set; Validate; WriteRunConfigFile.
#pragma once

#include <string>
#include <vector>

#include "common/status.h"
#include "learner/config.pb.h"
#include "learner/field_override.h"  // ApplyFieldAssignment: ApplyOverride on any message

namespace dfc::learner {

// What an empty AgentConfig.hidden_dims means (FQL's and DFC's [512] x 4).
inline constexpr int kDefaultHiddenDims[] = {512, 512, 512, 512};

// The hidden widths in effect: cfg.hidden_dims, or kDefaultHiddenDims when it is empty.
std::vector<int> HiddenDims(const AgentConfig& cfg);

// The shortest text that reads back as `v` ("-0.1", not "-0.10000000000000001"; 1e-05): how
// configs, flags and messages print a double.
std::string DoubleText(double v);

// The schema's defaults with every field explicitly set (hidden_dims filled in), so the message
// says everything a run uses even when serialised or compared field by field.
RunConfig DefaultRunConfig();

// `cfg` with every singular field explicitly set to the value it reads as, recursively, and
// hidden_dims filled in when empty: the complete form ToText prints. Two configs that train the
// same way have equal MakeExplicit forms.
RunConfig MakeExplicit(const RunConfig& cfg);

// Parses protobuf text format. Fields the text leaves out read as the schema's defaults. Errors
// name `source` (a file name, or e.g. "<string>") with 1-based line and column:
// "run.cfg:3:7: ...". Does not Validate.
StatusOr<RunConfig> ParseRunConfigText(const std::string& text, const std::string& source);

// Reads `path` and parses it as above (errors name the path).
StatusOr<RunConfig> LoadRunConfigFile(const std::string& path);

// Applies one `--set` assignment "path=value" (learner/field_override.h's ApplyFieldAssignment on
// the RunConfig):
//   - path is dotted through message fields from RunConfig ("agent.alpha"), or a bare field name
//     ("alpha", "steps") found in RunConfig first, then in its sub-messages, when exactly one
//     match exists; "agent=fql" therefore sets agent.agent, since RunConfig.agent is a message.
//   - value is parsed for the field's type: integers (range-checked), double / float (finite),
//     bool (true/false/1/0), string (as written), enum (value name or number); repeated fields
//     take a comma list ("hidden_dims=256,256") that replaces the whole list, and an empty value
//     clears it.
// Errors (cfg unchanged): no '=', unknown field (with the nearest names and the message's field
// list), a message field as the target, a value that does not parse as the field's type.
Status ApplyOverride(RunConfig* cfg, const std::string& assignment);

// Checks every value against its allowed range; the error names the field, the value found and
// what is allowed, e.g. "agent.discount = 1.5: must be in (0, 1]".
Status Validate(const RunConfig& cfg);

// MakeExplicit(cfg) in text format: every field printed, defaults included, so the text is the
// complete effective configuration and parses back (ParseRunConfigText) to MakeExplicit(cfg).
std::string ToText(const RunConfig& cfg);

// Writes ToText(cfg), with a comment header (what it is; the kernel set and matmul precision
// this host runs for it: nn::DescribePrecision), to `path` atomically: a temp file in the same
// directory, fsync, rename, fsync of the directory. On error `path` is untouched.
Status WriteRunConfigFile(const RunConfig& cfg, const std::string& path);

}  // namespace dfc::learner
