#include "learner/step_trace.h"

#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "common/column_row.h"
#include "common/columns.h"
#include "common/rng.h"
#include "learner/agent_options.h"
#include "learner/agents/agent_registry.h"
#include "learner/agents/agent_types.h"
#include "learner/agents/trace_parts.h"
#include "learner/config.h"
#include "replay/datasets/npz.h"

namespace dfc::learner {
namespace {

using Arrays = std::vector<std::pair<std::string, replay::NpyArray>>;

template <typename T>
replay::NpyArray Npy(const T* data, std::vector<std::int64_t> shape) {
  std::int64_t n = 1;
  for (std::int64_t s : shape) n *= s;
  if constexpr (std::is_same_v<T, float>) {
    return replay::MakeNpyF32(std::vector<float>(data, data + n), std::move(shape));
  } else {
    return replay::MakeNpyF64(std::vector<double>(data, data + n), std::move(shape));
  }
}

// One parameter block of an Mlp: its trace name, offset in the flat buffer and shape.
struct Block {
  std::string name;
  std::size_t offset;
  std::vector<std::int64_t> shape;
};

template <typename T>
std::vector<Block> Blocks(const nn::Mlp<T>& net) {
  std::vector<Block> out;
  const nn::MlpSpec& spec = net.spec();
  for (int l = 0; l < static_cast<int>(spec.hidden.size()); ++l) {
    const auto& lin = net.hidden_linear(l);
    const std::string h = "h" + std::to_string(l) + "/";
    out.push_back({h + "kernel", lin.w, {lin.in, lin.out}});
    out.push_back({h + "bias", lin.b, {lin.out}});
    if (spec.layer_norm) {
      out.push_back({h + "ln_scale", net.ln_scale_offset(l), {lin.out}});
      out.push_back({h + "ln_bias", net.ln_bias_offset(l), {lin.out}});
    }
  }
  const auto& lin = net.output_linear();
  out.push_back({"out/kernel", lin.w, {lin.in, lin.out}});
  out.push_back({"out/bias", lin.b, {lin.out}});
  return out;
}

// Every block of a flat buffer laid out as `net`'s parameters, as "<prefix>/<net>/<block>".
template <typename T>
void PutBlocks(Arrays& out, const std::string& prefix, const std::string& name,
               const nn::Mlp<T>& net, const T* flat) {
  for (const Block& b : Blocks(net)) {
    out.emplace_back(prefix + "/" + name + "/" + b.name, Npy(flat + b.offset, b.shape));
  }
}

template <typename T>
void PutNetsBefore(Arrays& out, const std::vector<TraceNet<T>>& nets) {
  for (const TraceNet<T>& n : nets) {
    PutBlocks(out, "before", n.name, *n.net, n.net->params().data());
    PutBlocks(out, "adam_m", n.name, *n.net, n.adam->first_moment().data());
    PutBlocks(out, "adam_v", n.name, *n.net, n.adam->second_moment().data());
    out.emplace_back("adam_step/" + n.name, replay::MakeNpyI64({n.adam->step()}, {}));
    if (n.target != nullptr) {
      PutBlocks(out, "before", n.name + "_target", *n.target, n.target->params().data());
    }
  }
}

template <typename T>
void PutNetsAfter(Arrays& out, const std::vector<TraceNet<T>>& nets) {
  for (const TraceNet<T>& n : nets) {
    PutBlocks(out, "grad", n.name, *n.net, n.net->grads().data());
    PutBlocks(out, "after", n.name, *n.net, n.net->params().data());
    if (n.target != nullptr) {
      PutBlocks(out, "after", n.name + "_target", *n.target, n.target->params().data());
    }
  }
}

std::string Bool(bool b) { return b ? "true" : "false"; }

std::string MetaJson(const AgentConfig& a, const AgentOptions& o, const StepTraceOptions& t) {
  std::ostringstream j;
  j.precision(17);
  j << "{\"agent\": \"" << o.agent << "\", \"dtype\": \""
    << (t.double_precision ? "float64" : "float32") << "\", \"obs_dim\": " << o.obs_dim
    << ", \"action_dim\": " << o.action_dim << ", \"hidden\": [";
  for (std::size_t i = 0; i < o.hidden.size(); ++i) j << (i ? ", " : "") << o.hidden[i];
  const nn::AdamOptions adam;
  j << "], \"actor_layer_norm\": " << Bool(o.actor_layer_norm)
    << ", \"critic_layer_norm\": " << Bool(o.critic_layer_norm) << ", \"discount\": " << o.discount
    << ", \"target_tau\": " << o.target_tau << ", \"alpha\": " << o.alpha
    << ", \"flow_steps\": " << o.flow_steps << ", \"q_agg\": \"" << a.q_agg()
    << "\", \"num_critics\": " << o.num_critics
    << ", \"normalize_q_loss\": " << Bool(o.normalize_q_loss) << ", \"actor_lr\": " << o.actor_lr
    << ", \"critic_lr\": " << o.critic_lr << ", \"flow_critic_lr\": " << o.flow_critic_lr
    << ", \"num_return_samples\": " << o.num_return_samples << ", \"main_critic\": \""
    << a.main_critic() << "\", \"huber_kappa\": " << o.huber_kappa
    << ", \"tau_per_sample\": " << Bool(o.tau_per_sample) << ", \"batch_size\": " << o.batch_size
    << ", \"adam_b1\": " << adam.beta1 << ", \"adam_b2\": " << adam.beta2
    << ", \"adam_eps\": " << adam.eps << ", \"layer_norm_eps\": 1e-06"
    << ", \"warm_steps\": " << t.warm_steps << ", \"perturb_targets\": " << t.perturb_targets
    << "}";
  return j.str();
}

// A random batch in the agents' layout (see WriteStepTrace): one vector per sample column
// (common/columns.h), drawn column after column in the list's order from Draw's distribution.
template <typename T>
struct RandomBatch {
  static constexpr double kObsStd = 4.0;

  int rows = 0;
#define DFC_RANDOM_COLUMN(name, width) std::vector<T> name;
  DFC_SAMPLE_COLUMNS(DFC_RANDOM_COLUMN)
#undef DFC_RANDOM_COLUMN

  RandomBatch(int n, int s, int a, Rng& rng) : rows(n) {
    const ColumnDims dims{.obs = static_cast<std::size_t>(s),
                          .action = static_cast<std::size_t>(a)};
#define DFC_DRAW_COLUMN(name, width)                        \
  name.resize(static_cast<std::size_t>(rows) * dims.width); \
  for (T & v : name) v = Draw(#name, rng);
    DFC_SAMPLE_COLUMNS(DFC_DRAW_COLUMN)
#undef DFC_DRAW_COLUMN
  }

  // Observations N(0, 4^2): wide enough that part of the one-step policy's actions fall outside
  // [-1, 1] at initialisation, so that the clips (the target action's, the actor's Q term's
  // gradient gate) are exercised; N(0, 1) leaves every |mu| below 0.8. Actions uniform inside
  // the bounds, masks 0 with probability 1/4; any other column N(0, 1).
  static T Draw(std::string_view column, Rng& rng) {
    if (column == "observations" || column == "next_observations") {
      return static_cast<T>(kObsStd * rng.Normal());
    }
    if (column == "actions") return static_cast<T>(rng.Uniform(-0.95, 0.95));
    if (column == "masks") return rng.UniformDouble() < 0.25 ? T(0) : T(1);
    return static_cast<T>(rng.Normal());
  }

  // The columns as the trace's batch/<name> arrays: width-one columns of shape (B), the others
  // (B, width), as the reference reads them.
  void PutColumns(Arrays& out, std::int64_t b, std::int64_t s, std::int64_t a) const {
    const ColumnDims dims{.obs = static_cast<std::size_t>(s),
                          .action = static_cast<std::size_t>(a)};
#define DFC_TRACE_COLUMN(name, width)          \
  out.emplace_back("batch/" #name,             \
                   DFC_ROW_IS_VALUE(width)     \
                       ? Npy(name.data(), {b}) \
                       : Npy(name.data(), {b, static_cast<std::int64_t>(dims.width)}));
    DFC_SAMPLE_COLUMNS(DFC_TRACE_COLUMN)
#undef DFC_TRACE_COLUMN
  }

  BatchView<T> View() const {
    BatchView<T> v;
    v.rows = rows;
#define DFC_VIEW_COLUMN(name, width) v.name = name.data();
    DFC_SAMPLE_COLUMNS(DFC_VIEW_COLUMN)
#undef DFC_VIEW_COLUMN
    return v;
  }
};

template <typename T, typename Impl>
Status TraceWith(const RunConfig& config, const StepTraceOptions& t, const std::string& path,
                 std::string* summary) {
  const AgentOptions o = AgentOptionsFromConfig(config, t.obs_dim, t.action_dim);
  auto agent = std::make_unique<Impl>(o);
  Rng batch_rng(t.batch_seed);
  StepMetrics metrics;
  for (int i = 0; i < t.warm_steps; ++i) {
    const RandomBatch<T> warm(o.batch_size, o.obs_dim, o.action_dim, batch_rng);
    DFC_RETURN_IF_ERROR_CTX(agent->TrainStep(warm.View(), metrics),
                            "warm-up step " + std::to_string(i + 1));
  }
  const RandomBatch<T> batch(o.batch_size, o.obs_dim, o.action_dim, batch_rng);
  TraceParts<T> before;
  agent->AppendTrace(before);
  for (const TraceNet<T>& n : before.nets) {
    if (n.target == nullptr) continue;
    T* p = n.target->params().data();
    for (const Block& b : Blocks(*n.target)) {
      std::int64_t size = 1;
      for (std::int64_t d : b.shape) size *= d;
      for (std::int64_t i = 0; i < size; ++i) {
        p[b.offset + i] += static_cast<T>(t.perturb_targets * batch_rng.Normal());
      }
    }
  }
  Arrays arrays;
  const std::string meta = MetaJson(config.agent(), o, t);
  arrays.emplace_back("meta_json", replay::NpyArray{"|u1",
                                                    {static_cast<std::int64_t>(meta.size())},
                                                    std::vector<char>(meta.begin(), meta.end())});
  const std::int64_t B = o.batch_size, S = o.obs_dim, A = o.action_dim;
  batch.PutColumns(arrays, B, S, A);
  PutNetsBefore(arrays, before.nets);

  DFC_RETURN_IF_ERROR_CTX(agent->TrainStep(batch.View(), metrics), "traced step");
  TraceParts<T> after;
  agent->AppendTrace(after);
  PutNetsAfter(arrays, after.nets);
  for (const TraceDraw<T>& d : after.draws) {
    arrays.emplace_back("draw/" + d.name, Npy(d.values.data(), d.shape));
  }
  for (const auto& [name, value] : metrics) {
    arrays.emplace_back(std::string("loss/") + name, replay::MakeNpyF64({value}, {}));
  }
  DFC_RETURN_IF_ERROR(replay::WriteNpz(path, arrays, /*compress=*/false));
  if (summary != nullptr) {
    *summary = o.agent + " (" + config.agent().main_critic() + ", " +
               (t.double_precision ? "double" : "float") + ") step " +
               std::to_string(t.warm_steps + 1) + ": " + std::to_string(arrays.size()) +
               " arrays in " + path;
  }
  return Status::Ok();
}

template <typename T>
Status TraceTyped(const RunConfig& config, const StepTraceOptions& t, const std::string& path,
                  std::string* summary) {
  return VisitAgentType<T>(
      config.agent().agent(),
      [&]<typename Impl>() -> Status {
        // Only the agents the reference covers have a trace (WriteStepTrace refused the others).
        if constexpr (requires(Impl & a, TraceParts<T> & p) { a.AppendTrace(p); }) {
          return TraceWith<T, Impl>(config, t, path, summary);
        } else {
          return Status::Error("trace: agent " + config.agent().agent() + " writes no trace");
        }
      },
      Status::Error("unknown agent '" + config.agent().agent() + "'"));
}

}  // namespace

Status WriteStepTrace(const RunConfig& config, const StepTraceOptions& options,
                      const std::string& path, std::string* summary) {
  DFC_RETURN_IF_ERROR(Validate(config));
  // Validate knows the name; a trace is only worth writing for an agent the reference checks.
  if (const AgentKind* kind = FindAgentKind(config.agent().agent());
      kind != nullptr && !kind->no_reference.empty()) {
    return Status::Error("agent " + config.agent().agent() +
                         " has no reference: " + std::string(kind->no_reference) +
                         "; trace one of " + ReferencedAgentNames());
  }
  if (options.obs_dim <= 0 || options.action_dim <= 0) {
    return Status::Error("trace: --obs-dim and --action-dim must be positive");
  }
  if (options.warm_steps < 0) return Status::Error("trace: --warm-steps must be 0 or more");
  if (!(options.perturb_targets >= 0)) {
    return Status::Error("trace: --perturb-targets must be 0 or more");
  }
  return options.double_precision ? TraceTyped<double>(config, options, path, summary)
                                  : TraceTyped<float>(config, options, path, summary);
}

}  // namespace dfc::learner
