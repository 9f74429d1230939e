#include "learner/presets.h"

#include <sstream>

namespace dfc::learner {
namespace {

constexpr std::int64_t kOgbenchSteps = 1000000;  // FQL / DFC default
constexpr std::int64_t kD4rlSteps = 500000;      // offline D4RL (FQL README, DFC table)
// FQL's offline-to-online protocol, every task: 1M offline steps (D4RL too), then 1M online.
constexpr std::int64_t kO2oOfflineSteps = 1000000;
constexpr std::int64_t kO2oOnlineSteps = 1000000;

const char kOgbenchNote[] =
    "DFC paper's per-environment table (FQL's alpha), applying to all 5 tasks of the "
    "environment; q_agg and discount from FQL's README flags.";
const char kO2oKeeps[] = " FQL's offline-to-online runs keep the offline alpha.";
const char kQaggSingle[] =
    " q_agg min is FQL's (its two-critic ensemble); dfc, fc and dc have one critic and get mean.";
const char kO2oNone[] =
    " FQL publishes no offline-to-online alpha for it; the offline alpha is used (reading A17).";
const char kPointmazeNote[] =
    "Not in the paper's table: uses the antmaze-navigate values, which are FQL's defaults "
    "(alpha 10, discount 0.99; q_agg at FQL's default mean), untuned for pointmaze.";
const char kD4rlAntmazeNote[] =
    "DFC paper's table (FQL's alpha); rewards are shifted r - 1 by the loader. 500K offline steps "
    "for offline D4RL; FQL's offline-to-online D4RL runs use 1M offline steps instead "
    "(o2o_offline_steps, which dfc launch uses) and keep the offline alpha.";
const char kAdroitNote[] =
    "DFC paper's table (FQL's alpha), q_agg min from FQL's README. 500K offline steps for offline "
    "D4RL; FQL's offline-to-online D4RL runs use 1M offline steps instead (o2o_offline_steps, "
    "which dfc launch uses).";

std::vector<TaskPreset> MakeTaskPresets() {
  std::vector<TaskPreset> rows;
  auto ogbench = [&](const std::string& env, double alpha, double discount, const char* q_agg,
                     std::optional<double> online_alpha, const std::string& o2o_note) {
    rows.push_back(TaskPreset{"ogbench/" + env, alpha, discount, q_agg, kOgbenchSteps, online_alpha,
                              kO2oOfflineSteps, kO2oOnlineSteps, kOgbenchNote + o2o_note});
  };
  ogbench("antmaze-large-navigate", 10, 0.99, "min", std::nullopt, kO2oNone);
  ogbench("antmaze-giant-navigate", 10, 0.995, "min", std::nullopt, kO2oNone);
  ogbench("humanoidmaze-medium-navigate", 30, 0.995, "mean", 100, "");
  ogbench("humanoidmaze-large-navigate", 30, 0.995, "mean", std::nullopt, kO2oNone);
  ogbench("antsoccer-arena-navigate", 10, 0.995, "mean", 30, "");
  ogbench("cube-single-play", 300, 0.99, "mean", std::nullopt, kO2oNone);
  ogbench("cube-double-play", 300, 0.99, "mean", std::nullopt, kO2oKeeps);
  ogbench("scene-play", 300, 0.99, "mean", std::nullopt, kO2oKeeps);
  ogbench("puzzle-3x3-play", 1000, 0.99, "mean", std::nullopt, kO2oNone);
  ogbench("puzzle-4x4-play", 1000, 0.99, "mean", std::nullopt, kO2oKeeps);
  for (const char* size : {"medium", "large", "giant", "teleport"}) {
    rows.push_back(TaskPreset{"ogbench/pointmaze-" + std::string(size) + "-navigate", 10, 0.99,
                              "mean", kOgbenchSteps, std::nullopt, kO2oOfflineSteps,
                              kO2oOnlineSteps, kPointmazeNote});
  }

  auto d4rl = [&](const std::string& task, double alpha, const char* q_agg,
                  std::optional<double> online_alpha, const char* note) {
    rows.push_back(TaskPreset{"d4rl/" + task, alpha, 0.99, q_agg, kD4rlSteps, online_alpha,
                              kO2oOfflineSteps, kO2oOnlineSteps, note});
  };
  d4rl("antmaze-umaze-v2", 10, "mean", std::nullopt, kD4rlAntmazeNote);
  d4rl("antmaze-umaze-diverse-v2", 10, "mean", std::nullopt, kD4rlAntmazeNote);
  d4rl("antmaze-medium-play-v2", 10, "mean", std::nullopt, kD4rlAntmazeNote);
  d4rl("antmaze-medium-diverse-v2", 10, "mean", std::nullopt, kD4rlAntmazeNote);
  d4rl("antmaze-large-play-v2", 3, "mean", std::nullopt, kD4rlAntmazeNote);
  d4rl("antmaze-large-diverse-v2", 3, "mean", std::nullopt, kD4rlAntmazeNote);
  // Adroit: FQL publishes O2O alphas for the cloned datasets only.
  d4rl("pen-human-v1", 10000, "min", std::nullopt, kAdroitNote);
  d4rl("pen-cloned-v1", 10000, "min", 1000, kAdroitNote);
  d4rl("pen-expert-v1", 3000, "min", std::nullopt, kAdroitNote);
  d4rl("door-human-v1", 30000, "min", std::nullopt, kAdroitNote);
  d4rl("door-cloned-v1", 30000, "min", 1000, kAdroitNote);
  d4rl("door-expert-v1", 30000, "min", std::nullopt, kAdroitNote);
  d4rl("hammer-human-v1", 30000, "min", std::nullopt, kAdroitNote);
  d4rl("hammer-cloned-v1", 10000, "min", 1000, kAdroitNote);
  d4rl("hammer-expert-v1", 30000, "min", std::nullopt, kAdroitNote);
  d4rl("relocate-human-v1", 10000, "min", std::nullopt, kAdroitNote);
  d4rl("relocate-cloned-v1", 30000, "min", 10000, kAdroitNote);
  d4rl("relocate-expert-v1", 30000, "min", std::nullopt, kAdroitNote);
  // The paper's pixel rows (visual-*) are left out: they need FQL's impala_small encoder, frame
  // stacking and random-shift augmentation, none of which this schema or the learner has.
  return rows;
}

std::vector<ScalePreset> MakeScalePresets() {
  return {
      ScalePreset{"paper",
                  {512, 512, 512, 512},
                  51,
                  10,
                  256,
                  "The paper's network and sample sizes (FQL / DFC): MLP [512] x 4, M 51, K 10, "
                  "batch 256. Identical to the schema's defaults; naming it makes a run's intent "
                  "explicit and undoes an earlier scale preset."},
      // Same algorithm, smaller compute, for CPU runs that finish in minutes. A DFC step is
      // dominated by the K-step return ODE over B*M rows through the critic MLP, so its cost
      // scales with M * K * width^2 * (hidden layers - 1): [256, 256] with M 16 and K 5 is roughly
      // 1/70 of the paper-size ODE. Batch stays 256 so the gradient noise, and with it the
      // learning-rate and alpha tuning, stays comparable to the paper's.
      ScalePreset{"cpu-small",
                  {256, 256},
                  16,
                  5,
                  256,
                  "Small compute for CPU runs in minutes: MLP [256, 256], M 16, K 5, batch 256. "
                  "Same algorithm and task hyperparameters as the paper; DFC's per-step cost "
                  "scales with M * K * width^2, so its return ODE, most of a DFC step, is roughly "
                  "70x cheaper. Results are not comparable to the paper's numbers."},
  };
}

const std::vector<TaskPreset>& TaskPresets() {
  static const std::vector<TaskPreset> rows = MakeTaskPresets();
  return rows;
}

const std::vector<ScalePreset>& ScalePresets() {
  static const std::vector<ScalePreset> rows = MakeScalePresets();
  return rows;
}

std::string Num(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

void AppendProvenance(RunConfig* cfg, const std::string& name) {
  cfg->set_preset(cfg->preset().empty() ? name : cfg->preset() + "," + name);
}

// The error for a name that is no preset: lists every known name (PresetNames, in presets.h).
Status UnknownPreset(const std::string& name) {
  std::string known;
  for (const std::string& n : PresetNames()) known += (known.empty() ? "" : ", ") + n;
  return Status::Error("unknown preset \"" + name + "\"; known presets: " + known);
}

}  // namespace

std::vector<std::string> PresetNames() {
  std::vector<std::string> names;
  for (const TaskPreset& p : TaskPresets()) names.push_back(p.name);
  for (const ScalePreset& p : ScalePresets()) names.push_back(p.name);
  return names;
}

const TaskPreset* FindTaskPreset(const std::string& name) {
  for (const TaskPreset& p : TaskPresets()) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

const ScalePreset* FindScalePreset(const std::string& name) {
  for (const ScalePreset& p : ScalePresets()) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

Status ApplyPreset(RunConfig* cfg, const std::string& name) {
  if (const TaskPreset* p = FindTaskPreset(name)) {
    AgentConfig* a = cfg->mutable_agent();
    a->set_alpha(p->alpha);
    a->set_discount(p->discount);
    // FQL's ensemble aggregation; the single-critic agents have no ensemble (config.proto).
    a->set_q_agg(a->agent() == "fql" ? p->q_agg : "mean");
    cfg->set_steps(p->steps);
    cfg->set_o2o_offline_steps(p->o2o_offline_steps);
    cfg->set_online_steps(p->online_steps);
    cfg->set_o2o_alpha(p->online_alpha.value_or(0));
    AppendProvenance(cfg, name);
    return Status::Ok();
  }
  if (const ScalePreset* p = FindScalePreset(name)) {
    AgentConfig* a = cfg->mutable_agent();
    a->clear_hidden_dims();
    for (int d : p->hidden_dims) a->add_hidden_dims(d);
    a->set_num_return_samples(p->num_return_samples);
    a->set_flow_steps(p->flow_steps);
    a->set_batch_size(p->batch_size);
    AppendProvenance(cfg, name);
    return Status::Ok();
  }
  return UnknownPreset(name);
}

std::string DescribePreset(const std::string& name) {
  if (const TaskPreset* p = FindTaskPreset(name)) {
    std::string text =
        p->name + ": alpha " + Num(p->alpha) + ", discount " + Num(p->discount) + ", q_agg " +
        p->q_agg + " (fql; mean for dfc, fc, dc), " + std::to_string(p->steps) +
        " offline steps; offline-to-online: " + std::to_string(p->o2o_offline_steps) +
        " offline + " + std::to_string(p->online_steps) + " online steps, alpha " +
        Num(p->online_alpha.value_or(p->alpha)) + " in both phases" +
        (p->online_alpha ? " (FQL README)" : "") + ". " + p->note +
        (p->q_agg == "min" ? kQaggSingle : "");
    return text;
  }
  if (const ScalePreset* p = FindScalePreset(name)) {
    std::string dims;
    for (int d : p->hidden_dims) dims += (dims.empty() ? "" : ", ") + std::to_string(d);
    return p->name + ": hidden_dims [" + dims + "], num_return_samples " +
           std::to_string(p->num_return_samples) + ", flow_steps " + std::to_string(p->flow_steps) +
           ", batch_size " + std::to_string(p->batch_size) + ". " + p->note;
  }
  return "";
}

}  // namespace dfc::learner
