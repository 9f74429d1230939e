#include "deploy/cli/report_cmd.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "actor/envs/registry.h"
#include "actor/maze_figure.h"
#include "actor/rollout.h"
#include "common/atomic_file.h"
#include "common/log/csv_table.h"
#include "common/plot/figure.h"
#include "deploy/cli/command.h"
#include "deploy/cli/curve_figures.h"
#include "deploy/cli/report_model.h"
#include "deploy/cli/return_figure.h"
#include "learner/agent_checkpoint.h"
#include "learner/config.h"
#include "learner/trainer/acting_policy.h"
#include "replay/datasets/load.h"
#include "replay/datasets/npz_dataset.h"

namespace dfc::deploy {
namespace {

namespace fs = std::filesystem;

struct Options {
  std::string run;
  std::string out;
  std::vector<std::string> states;  // "x,y"
  int episodes = 20;
  std::uint64_t seed = 12345;
};

constexpr char kCommand[] = "report";

std::string Fmt(const char* format, double v) {
  char b[64];
  std::snprintf(b, sizeof(b), format, v);
  return b;
}

// The whole file, or "" when it cannot be read.
std::string ReadText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::optional<logging::CsvTable> ReadIfPresent(const fs::path& p) {
  if (!fs::exists(p)) return std::nullopt;
  auto t = logging::ReadCsvTable(p.string());
  if (!t.ok()) return std::nullopt;
  return std::move(t).value();
}

// Figure: the critics' return distributions at one (s, a), as CDFs (return_figure.h).
StatusOr<std::string> ReturnFigure(learner::Agent& agent, const float* obs, const float* action,
                                   const std::string& title, const std::string& path) {
  const learner::ReturnDistribution d = agent.Inspect(obs, action);
  std::vector<double> main(d.main.begin(), d.main.end()), flow(d.flow.begin(), d.flow.end());
  const plot::Figure f =
      ReturnCdfFigure({.title = title, .main = main, .flow = flow, .mean = d.main_mean});
  DFC_RETURN_IF_ERROR(f.Save(path));
  std::ostringstream line;
  line << "mean " << Fmt("%.2f", d.main_mean);
  if (!main.empty()) {
    line << "; main critic quantiles " << Fmt("%.2f", main.front()) << " .. "
         << Fmt("%.2f", main.back());
  }
  if (!flow.empty()) {
    line << "; flow critic samples " << Fmt("%.2f", flow.front()) << " .. "
         << Fmt("%.2f", flow.back());
  }
  return line.str();
}

int Run(const Options& o) {
  const fs::path run = fs::path(o.run).lexically_normal();
  if (!fs::is_directory(run)) return Fail(kCommand, o.run + " is not a run directory");
  const fs::path out = o.out.empty() ? run / "report" : fs::path(o.out);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) return Fail(kCommand, "cannot create " + out.string() + ": " + ec.message());
  auto cfg = learner::LoadRunConfigFile((run / "config.txt").string());
  if (!cfg.ok())
    return Fail(kCommand, cfg.status().message() + " (is " + o.run + " a dfc run directory?)");
  const auto eval = ReadIfPresent(run / "eval.csv");
  const auto metrics = ReadIfPresent(run / "metrics.csv");
  const ReportModel model =
      BuildReportModel(run.string(), *cfg, eval, metrics, ReadText(run / "phases.json"),
                       ReadText(run / "logs" / "replay.log"));
  // The figures the model's sections link to.
  ReportFigures figures;
  if (model.has_evals) {
    auto s = EvalCurveFigure(
        *eval, "success", "success_std",
        {"evaluation success rate", "success rate (%)", model.online_start, 0, 100});
    figures.success = s.ok() && s->Save((out / "success.png").string()).ok();
    auto r = EvalCurveFigure(*eval, "return_mean", "return_std",
                             {"evaluation return", "return (undiscounted)", model.online_start});
    figures.returns = r.ok() && r->Save((out / "return.png").string()).ok();
  }
  if (metrics) {
    auto page = MakeMetricsPage(*metrics, model.online_start);
    figures.metrics =
        page.ok() && plot::SaveFigure(page->canvas, (out / "metrics.png").string()).ok();
  }
  std::ostringstream md;
  md << RenderReport(model, figures);

  // The final policy in the env, and its critics' return distributions.
  auto loaded = learner::LoadAgent(run.string());
  auto env = actor::MakeMazeEnv(cfg->env());
  if (loaded.ok() && env.ok()) {
    learner::Agent& agent = *loaded->agent;
    auto policy = learner::MakeActingPolicy(agent);
    if (policy.ok()) {
      (*policy)->set_deterministic(true);
      replay::OgbenchEpisodes traj;
      const actor::EvalSummary s = actor::Evaluate(**env, **policy, o.episodes, o.seed, &traj);
      const std::string traj_path = (out / "trajectories.npz").string();
      if (replay::SaveOgbenchNpz(traj_path, traj).ok()) {
        auto data = replay::LoadDataset(traj_path, cfg->env());
        if (data.ok()) {
          plot::Figure f = actor::MakeMazeFigure((*env)->maze());
          std::vector<actor::XyPath> paths;
          actor::XyPath p;
          for (std::int64_t i = 0; i < data->size(); ++i) {
            p.xs.push_back(data->observations[2 * i]);
            p.ys.push_back(data->observations[2 * i + 1]);
            if (data->terminals[i] > 0.5) {
              p.xs.push_back(data->next_observations[2 * i]);
              p.ys.push_back(data->next_observations[2 * i + 1]);
              paths.push_back(std::move(p));
              p = {};
            }
          }
          actor::AddTrajectories(f, paths);
          if (f.Save((out / "trajectories.png").string()).ok()) {
            md << "## The final policy (step " << loaded->step << ")\n\n"
               << s.episodes << " evaluation episodes: success " << Fmt("%.1f", s.success)
               << " %, return " << Fmt("%.1f", s.mean_return)
               << ".\n\n![trajectories](trajectories.png)\n\n";
          }
        }
      }
      // Return distributions at chosen states, for the policy's action there.
      std::vector<std::array<float, 2>> states;
      for (const std::string& text : o.states) {
        float x = 0, y = 0;
        if (std::sscanf(text.c_str(), "%f,%f", &x, &y) == 2) states.push_back({x, y});
      }
      if (states.empty()) {
        const auto start = (*env)->grid().Center((*env)->maze().start);
        const auto goal = (*env)->grid().Center((*env)->maze().goal);
        states.push_back({float(start[0]), float(start[1])});
        states.push_back({float((start[0] + goal[0]) / 2), float((start[1] + goal[1]) / 2)});
      }
      md << "## Return distributions\n\nAt each state, for the final policy's action there "
            "(one draw of its noise):\n\n";
      Rng rng(o.seed);
      for (std::size_t k = 0; k < states.size(); ++k) {
        float action[2];
        (*policy)->Act(states[k].data(), action, rng);
        const std::string name = "returns-" + std::to_string(k) + ".png";
        char title[160];
        std::snprintf(title, sizeof(title), "return at s = (%.1f, %.1f), a = (%.2f, %.2f)",
                      states[k][0], states[k][1], action[0], action[1]);
        auto line = ReturnFigure(agent, states[k].data(), action, title, (out / name).string());
        if (line.ok())
          md << "- " << title << ": " << *line << "\n\n  ![" << name << "](" << name << ")\n\n";
      }
    }
  } else if (!loaded.ok()) {
    md << "No checkpoint to evaluate: " << loaded.status().message() << "\n\n";
  }

  const std::string md_path = (out / "report.md").string();
  if (Status s = WriteFileAtomically(md_path, md.str()); !s.ok())
    return Fail(kCommand, s.message());
  std::cout << md_path << std::endl;
  return 0;
}

}  // namespace

void AddReportCommand(CLI::App& app) {
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "report",
      "A Markdown report of a run: evaluations, learning curves, trajectories, return "
      "distributions, throughput");
  cmd->add_option("run", o->run, "Run directory (of dfc launch or dfc train)")->required();
  cmd->add_option("--out", o->out, "Output directory (default RUN/report)");
  cmd->add_option("--state", o->states,
                  "x,y of a state whose return distributions to draw, both critics' as CDFs "
                  "(repeatable; default: the task's start and a point halfway to the goal)");
  cmd->add_option("--episodes", o->episodes, "Evaluation episodes for the trajectories")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  OnRun(cmd, [o] { return Run(*o); });
}

}  // namespace dfc::deploy
