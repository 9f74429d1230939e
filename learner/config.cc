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
#include "common/nn/matmul_precision.h"
#include "common/text.h"
#include "learner/agents/agent_registry.h"

namespace dfc::learner {
namespace {

namespace pb = google::protobuf;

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

Status ApplyOverride(RunConfig* cfg, const std::string& assignment) {
  return ApplyFieldAssignment(cfg, assignment);
}

Status Validate(const RunConfig& cfg) {
  const AgentConfig& a = cfg.agent();
  if (FindAgentKind(a.agent()) == nullptr) {
    return Status::Error("agent.agent = \"" + a.agent() + "\": must be one of " + AgentNames());
  }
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
  DFC_RETURN_IF_ERROR(
      OneOf("agent.matmul_precision", a.matmul_precision(), {"fp32", "bf16_inference"}));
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
  // What the gradient-free products run on this host (kernel set / effective precision): a
  // comment, since it is a fact of the host and not a setting (checkpoints record it too).
  nn::MatmulPrecision requested = nn::MatmulPrecision::kFp32;
  nn::ParseMatmulPrecision(cfg.agent().matmul_precision(), &requested);
  const std::string text =
      "# dfc effective run configuration (dfc.learner.RunConfig, learner/config.proto)\n"
      "# matmul: " +
      nn::DescribePrecision(requested) + " (agent.matmul_precision on the host that wrote this)\n" +
      ToText(cfg);
  DFC_RETURN_IF_ERROR_CTX(WriteFileAtomically(path, text), "writing config " + path);
  return Status::Ok();
}

}  // namespace dfc::learner
