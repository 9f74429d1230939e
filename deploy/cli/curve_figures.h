// The figures of `dfc plot curves`, built from a run's logs (common/log/csv_table.h):
//
//   EvalCurveFigure    one eval.csv column (success, return_mean) against step: line and dots,
//                      with a light band of +- the matching std column when the log has it
//   MetricsPage        every column of metrics.csv (the training losses and rates) against step,
//                      one small figure each, tiled into one page; flags (columns of only 0 and
//                      1, such as `online`) get no panel
//
// Both draw a dashed "online" marker at the offline -> online switch when one is given. Steps
// are the "step" column; rows whose value is missing (an empty cell) break the line there.
//
// Thread-safety: pure functions of their arguments.
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/log/csv_table.h"
#include "common/plot/canvas.h"
#include "common/plot/figure.h"
#include "common/status.h"

namespace dfc::deploy {

struct CurveOptions {
  std::string title;
  std::string y_label;
  std::optional<std::int64_t> online_start;  // step of the offline -> online switch
  // The band is cut to the values the quantity can take (a success rate: 0 to 100).
  double band_min = -INFINITY;
  double band_max = INFINITY;
};

// `column` of `log` against its "step"; the band is +- `std_column` when that is non-empty and
// present. Errors name the file and the missing column ("step" or `column`).
StatusOr<plot::Figure> EvalCurveFigure(const logging::CsvTable& log, const std::string& column,
                                       const std::string& std_column, const CurveOptions& options);

struct MetricsPage {
  plot::Canvas canvas;
  int plotted = 0;   // metric columns drawn
  int left_out = 0;  // metric columns beyond what one page holds
};

// One small figure per column other than step, wall_s and the flags (every finite value 0 or 1),
// in file order, three per row. Errors: no "step" column, or no metric column besides those.
StatusOr<MetricsPage> MakeMetricsPage(const logging::CsvTable& log,
                                      std::optional<std::int64_t> online_start);

}  // namespace dfc::deploy
