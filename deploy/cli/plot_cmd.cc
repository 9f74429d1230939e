#include "deploy/cli/plot_cmd.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "actor/envs/maze_specs.h"
#include "actor/maze_figure.h"
#include "common/log/csv_table.h"
#include "deploy/cli/command.h"
#include "deploy/cli/curve_figures.h"
#include "replay/datasets/load.h"

namespace dfc::deploy {
namespace {

namespace fs = std::filesystem;

struct TrajectoriesOptions {
  std::string file;
  std::string env;
  int episodes = 20;
  std::string out;
};

struct CurvesOptions {
  std::string run_dir;
  std::string out;
  std::int64_t online_start = -1;  // < 0: no marker
};

int Fail(const char* sub, const std::string& message, int code = 1) {
  return deploy::Fail(std::string("plot ") + sub, message, code);
}

// Empty when `path` ends in .png, .svg or .pdf (any case), else what is wrong with it. Checked
// before any work, so a typo costs nothing.
std::string BadFigureExtension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".png" || ext == ".svg" || ext == ".pdf") return "";
  const std::string found = ext.empty() ? "has no extension" : "has the extension \"" + ext + "\"";
  return "--out " + path + " " + found + "; figures are written as .png, .svg or .pdf";
}

// "DIR/curves.png" -> "DIR/curves-return.png".
std::string WithSuffix(const std::string& path, const std::string& suffix) {
  fs::path p(path);
  const std::string ext = p.extension().string();
  p.replace_extension();
  return p.string() + suffix + ext;
}

// The xy of the first `max_episodes` episodes: each episode's observations (first two values),
// then its last next_observation, where the point ended up.
std::vector<actor::XyPath> EpisodePaths(const replay::Dataset& d, int max_episodes) {
  std::vector<actor::XyPath> paths;
  actor::XyPath path;
  const auto dim = static_cast<std::size_t>(d.obs_dim);
  for (std::int64_t r = 0; r < d.size() && static_cast<int>(paths.size()) < max_episodes; ++r) {
    const auto row = static_cast<std::size_t>(r) * dim;
    path.xs.push_back(d.observations[row]);
    path.ys.push_back(d.observations[row + 1]);
    // The last row closes an episode even when the file was cut mid-episode.
    if (d.terminals[static_cast<std::size_t>(r)] == 1.0f || r + 1 == d.size()) {
      path.xs.push_back(d.next_observations[row]);
      path.ys.push_back(d.next_observations[row + 1]);
      paths.push_back(std::move(path));
      path = {};
    }
  }
  return paths;
}

int RunTrajectories(const TrajectoriesOptions& o) {
  const std::string out =
      o.out.empty() ? fs::path(o.file).replace_extension(".png").string() : o.out;
  if (const std::string bad = BadFigureExtension(out); !bad.empty()) {
    return Fail("trajectories", bad, 2);
  }
  auto spec = actor::FindMazeSpec(o.env);
  if (!spec.ok()) return Fail("trajectories", spec.status().message(), 2);
  auto data = replay::LoadDataset(o.file, o.env);
  if (!data.ok()) return Fail("trajectories", data.status().message());
  if (data->obs_dim < 2) {
    return Fail("trajectories", o.file + " has observations of " + std::to_string(data->obs_dim) +
                                    " values; drawing needs x and y first");
  }
  if (data->size() == 0) return Fail("trajectories", o.file + " holds no transitions");

  const std::vector<actor::XyPath> paths = EpisodePaths(*data, o.episodes);
  const std::int64_t total = data->episodes();
  actor::MazeFigureOptions fo;
  fo.title = o.env + ": " + std::to_string(paths.size()) + " of " + std::to_string(total) +
             " episodes of " + fs::path(o.file).filename().string();
  plot::Figure figure = actor::MakeMazeFigure(*spec, fo);
  actor::AddTrajectories(figure, paths);
  if (Status s = figure.Save(out); !s.ok()) return Fail("trajectories", s.message());
  std::cout << out << std::endl;
  return 0;
}

// Reads DIR/NAME if it exists: nullopt when absent, an error when unreadable or malformed.
StatusOr<std::optional<logging::CsvTable>> ReadIfPresent(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return std::optional<logging::CsvTable>();
  DFC_ASSIGN_OR_RETURN(auto table, logging::ReadCsvTable(path.string()));
  return std::optional<logging::CsvTable>(std::move(table));
}

int RunCurves(const CurvesOptions& o) {
  const fs::path dir = fs::path(o.run_dir).lexically_normal();
  const std::string out = o.out.empty() ? (dir / "curves.png").string() : o.out;
  if (const std::string bad = BadFigureExtension(out); !bad.empty()) return Fail("curves", bad, 2);
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    return Fail("curves", o.run_dir +
                              " is not a directory (give a run directory of `dfc train "
                              "--out`, holding eval.csv and / or metrics.csv)");
  }
  auto eval = ReadIfPresent(dir / "eval.csv");
  if (!eval.ok()) return Fail("curves", eval.status().message());
  auto metrics = ReadIfPresent(dir / "metrics.csv");
  if (!metrics.ok()) return Fail("curves", metrics.status().message());
  if (!*eval && !*metrics) {
    return Fail("curves", o.run_dir +
                              " holds neither eval.csv nor metrics.csv: not a run "
                              "directory of `dfc train --out`, or a run not yet logging");
  }

  std::optional<std::int64_t> online;
  if (o.online_start >= 0) online = o.online_start;
  // "runs/x/" and "runs/x" both name the run "x".
  std::string run = dir.filename().string();
  if (run.empty() || run == ".") run = dir.parent_path().filename().string();
  if (run.empty()) run = o.run_dir;

  std::vector<std::string> written;
  if (*eval) {
    const logging::CsvTable& log = **eval;
    auto success = EvalCurveFigure(
        log, "success", "success_std",
        {run + ": evaluation success rate", "success rate (%)", online, 0.0, 100.0});
    if (!success.ok()) return Fail("curves", success.status().message());
    auto ret = EvalCurveFigure(log, "return_mean", "return_std",
                               {run + ": evaluation return", "return (undiscounted)", online});
    if (!ret.ok()) return Fail("curves", ret.status().message());
    const std::string ret_path = WithSuffix(out, "-return");
    if (Status s = success->Save(out); !s.ok()) return Fail("curves", s.message());
    written.push_back(out);
    if (Status s = ret->Save(ret_path); !s.ok()) return Fail("curves", s.message());
    written.push_back(ret_path);
  }
  if (*metrics) {
    auto page = MakeMetricsPage(**metrics, online);
    if (!page.ok()) return Fail("curves", page.status().message());
    if (page->left_out > 0) {
      std::fprintf(stderr,
                   "dfc plot curves: %d metric columns do not fit one page; drew the first %d\n",
                   page->left_out, page->plotted);
    }
    const std::string path = WithSuffix(out, "-metrics");
    if (Status s = plot::SaveFigure(page->canvas, path); !s.ok())
      return Fail("curves", s.message());
    written.push_back(path);
  }
  for (const std::string& path : written) std::cout << path << std::endl;
  return 0;
}

}  // namespace

void AddPlotCommands(CLI::App& app) {
  CLI::App* plot = app.add_subcommand(
      "plot", "Figures as PNG, SVG or PDF: trajectories over a maze, a run's learning curves");
  plot->require_subcommand(1);

  auto t = std::make_shared<TrajectoriesOptions>();
  CLI::App* traj = plot->add_subcommand(
      "trajectories",
      "Draw a trajectory file's episodes (`dfc eval --trajectories`, `dfc dataset generate`) over "
      "the env's maze: walls, start, goal (its success radius), teleporters, risky cells");
  traj->add_option("FILE", t->file, "OGBench-layout .npz (or any dataset file dfc reads)")
      ->required();
  traj->add_option("--env", t->env, "The maze task, e.g. pointmaze-medium-navigate-v0")->required();
  traj->add_option("--episodes", t->episodes, "Draw the first N episodes")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  traj->add_option("--out", t->out, "Output .png, .svg or .pdf (default: FILE with .png)");
  OnRun(traj, [t] { return RunTrajectories(*t); });

  auto c = std::make_shared<CurvesOptions>();
  CLI::App* curves = plot->add_subcommand(
      "curves",
      "Draw a run's learning curves: success rate and return (eval.csv, with +- std bands) and "
      "every training metric (metrics.csv)");
  curves->add_option("RUN_DIR", c->run_dir, "Run directory (`dfc train --out`)")->required();
  curves->add_option(
      "--out", c->out,
      "Success figure .png, .svg or .pdf (default: RUN_DIR/curves.png); the return goes "
      "to OUT-return.EXT, the training metrics to OUT-metrics.EXT");
  curves
      ->add_option("--online-start", c->online_start,
                   "Step of the offline -> online switch: a dashed \"online\" marker")
      ->check(CLI::NonNegativeNumber);
  OnRun(curves, [c] { return RunCurves(*c); });
}

}  // namespace dfc::deploy
