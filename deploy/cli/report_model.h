// ReportModel: what `dfc report` says about a run, as a pure function of what the run left —
// its config, eval.csv, metrics.csv, phases.json and the replay's log — and its Markdown. The
// command (report_cmd.cc) reads the files, builds the model, draws the figures the model's
// sections link to, and appends what needs the agent itself (the final policy's rollouts and
// its return distributions). Tests build models from tables without a run.
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/log/csv_table.h"
#include "learner/config.pb.h"

namespace dfc::deploy {

struct ReportEval {
  double step = 0;
  bool online = false;
  double success = 0;  // percent
  double return_mean = 0;
  double episodes = NAN;  // NaN when eval.csv has no episodes column
};

struct ReportModel {
  std::string name;  // the run directory's name
  std::string run_dir;
  std::string env, agent, presets;
  // The offline -> online switch: phases.json's offline_steps, else the last metrics row before
  // the first one flagged online; none for an offline-only run.
  std::optional<std::int64_t> online_start;
  bool has_evals = false;
  std::vector<ReportEval> evals;
  double success_before = NAN, success_after = NAN;  // the last offline / online evaluation
  bool has_throughput = false;
  double steps_per_s_offline = NAN, steps_per_s_online = NAN, wall_s = NAN;
  std::string replay_counters;  // the replay's last "replay: stopped; ..." line, without the prefix
};

// phases_json: RUN/phases.json's text ("" when absent); replay_log: RUN/logs/replay.log's text.
ReportModel BuildReportModel(const std::string& run_dir, const learner::RunConfig& cfg,
                             const std::optional<logging::CsvTable>& eval,
                             const std::optional<logging::CsvTable>& metrics,
                             const std::string& phases_json, const std::string& replay_log);

// The figures the command managed to draw, for the Markdown to link.
struct ReportFigures {
  bool success = false, returns = false, metrics = false;
};

// The report's first part: the run table, evaluations, training, throughput, replay counters.
std::string RenderReport(const ReportModel& model, const ReportFigures& figures);

}  // namespace dfc::deploy
