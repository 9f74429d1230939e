#include "deploy/cli/report_model.h"

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

namespace dfc::deploy {
namespace {

std::string Fmt(const char* format, double v) {
  char b[64];
  std::snprintf(b, sizeof(b), format, v);
  return b;
}

double Mean(const std::vector<double>& v, std::size_t from, std::size_t to) {
  double s = 0;
  int n = 0;
  for (std::size_t i = from; i < to && i < v.size(); ++i) {
    if (std::isfinite(v[i])) {
      s += v[i];
      ++n;
    }
  }
  return n > 0 ? s / n : NAN;
}

std::optional<std::int64_t> OnlineStart(const std::string& phases_json,
                                        const std::optional<logging::CsvTable>& metrics) {
  if (!phases_json.empty()) {
    const nlohmann::json j =
        nlohmann::json::parse(phases_json, nullptr, /*allow_exceptions=*/false);
    if (j.is_object() && j.contains("offline_steps") && j.contains("online_steps") &&
        j["online_steps"].get<std::int64_t>() > 0) {
      return j["offline_steps"].get<std::int64_t>();
    }
    if (j.is_object() && j.contains("online_steps")) return std::nullopt;  // offline only
  }
  if (!metrics) return std::nullopt;
  const auto* online = metrics->Find("online");
  const auto* step = metrics->Find("step");
  if (online == nullptr || step == nullptr) return std::nullopt;
  for (std::size_t i = 0; i < online->size(); ++i) {
    if ((*online)[i] > 0.5) {
      return i == 0 ? static_cast<std::int64_t>((*step)[0])
                    : static_cast<std::int64_t>((*step)[i - 1]);
    }
  }
  return std::nullopt;
}

}  // namespace

ReportModel BuildReportModel(const std::string& run_dir, const learner::RunConfig& cfg,
                             const std::optional<logging::CsvTable>& eval,
                             const std::optional<logging::CsvTable>& metrics,
                             const std::string& phases_json, const std::string& replay_log) {
  ReportModel m;
  m.run_dir = run_dir;
  m.name = std::filesystem::path(run_dir).filename().string();
  m.env = cfg.env();
  m.agent = cfg.agent().agent();
  m.presets = cfg.preset().empty() ? "none" : cfg.preset();
  m.online_start = OnlineStart(phases_json, metrics);
  if (eval) {
    const auto* step = eval->Find("step");
    const auto* success = eval->Find("success");
    const auto* ret = eval->Find("return_mean");
    const auto* eps = eval->Find("episodes");
    const auto* on = eval->Find("online");
    if (step && success && ret) {
      m.has_evals = true;
      for (std::size_t i = 0; i < step->size(); ++i) {
        ReportEval e{.step = (*step)[i],
                     .online = on != nullptr && (*on)[i] > 0.5,
                     .success = (*success)[i],
                     .return_mean = (*ret)[i],
                     .episodes = eps ? (*eps)[i] : NAN};
        (e.online ? m.success_after : m.success_before) = e.success;
        m.evals.push_back(e);
      }
    }
  }
  if (metrics) {
    const auto* sps = metrics->Find("steps_per_s");
    const auto* step = metrics->Find("step");
    const auto* wall = metrics->Find("wall_s");
    if (sps && step) {
      m.has_throughput = true;
      std::size_t split = sps->size();
      for (std::size_t i = 0; m.online_start && i < step->size(); ++i) {
        if ((*step)[i] > *m.online_start) {
          split = i;
          break;
        }
      }
      m.steps_per_s_offline = Mean(*sps, 0, split);
      if (m.online_start) m.steps_per_s_online = Mean(*sps, split, sps->size());
      if (wall && !wall->empty()) m.wall_s = wall->back();
    }
  }
  std::istringstream log(replay_log);
  std::string line;
  const std::string prefix = "replay: stopped; ";
  while (std::getline(log, line)) {
    if (line.rfind(prefix, 0) == 0) m.replay_counters = line.substr(prefix.size());
  }
  return m;
}

std::string RenderReport(const ReportModel& m, const ReportFigures& figures) {
  std::ostringstream md;
  md << "# dfc run report: " << m.name << "\n\n";
  md << "| | |\n|---|---|\n";
  md << "| env | `" << m.env << "` |\n";
  md << "| agent | `" << m.agent << "` |\n";
  md << "| presets | `" << m.presets << "` |\n";
  md << "| offline -> online switch | "
     << (m.online_start ? "step " + std::to_string(*m.online_start) : std::string("offline only"))
     << " |\n";
  md << "| run directory | `" << m.run_dir << "` |\n\n";
  if (m.has_evals) {
    md << "## Evaluations\n\n| step | phase | success (%) | return | episodes |\n"
          "|---:|---|---:|---:|---:|\n";
    for (const ReportEval& e : m.evals) {
      md << "| " << Fmt("%.0f", e.step) << " | " << (e.online ? "online" : "offline") << " | "
         << Fmt("%.1f", e.success) << " | " << Fmt("%.1f", e.return_mean) << " | "
         << (std::isnan(e.episodes) ? "" : Fmt("%.0f", e.episodes)) << " |\n";
    }
    md << "\nSuccess before online fine-tuning: **" << Fmt("%.1f", m.success_before)
       << " %**; after: **" << Fmt("%.1f", m.success_after) << " %**.\n\n";
    if (figures.success) md << "![success](success.png)\n\n";
    if (figures.returns) md << "![return](return.png)\n\n";
  } else {
    md << "No evaluations (eval.csv) in this run.\n\n";
  }
  if (figures.metrics) md << "## Training\n\n![metrics](metrics.png)\n\n";
  if (m.has_throughput) {
    md << "## Throughput\n\n| | |\n|---|---:|\n";
    md << "| learner steps/s, offline | " << Fmt("%.1f", m.steps_per_s_offline) << " |\n";
    if (m.online_start) {
      md << "| learner steps/s, online (held to the actors' env steps) | "
         << Fmt("%.1f", m.steps_per_s_online) << " |\n";
    }
    if (!std::isnan(m.wall_s)) {
      md << "| wall time of training (s) | " << Fmt("%.0f", m.wall_s) << " |\n";
    }
    md << "\n";
  }
  if (!m.replay_counters.empty()) {
    md << "Replay counters at the end: `" << m.replay_counters << "`\n\n";
  }
  return md.str();
}

}  // namespace dfc::deploy
