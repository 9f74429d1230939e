#include "deploy/cli/manip_generate.h"

#include <algorithm>
#include <cstdio>
#include <optional>

#include "actor/experts/manip_collector.h"
#include "common/cpu_cores.h"
#include "common/log/progress.h"
#include "common/perf/stats.h"
#include "replay/datasets/npz_dataset.h"

namespace dfc::deploy {

std::string ValPath(const std::string& out) {
  const std::string ext = ".npz";
  if (out.size() >= ext.size() && out.compare(out.size() - ext.size(), ext.size(), ext) == 0) {
    return out.substr(0, out.size() - ext.size()) + "-val.npz";
  }
  return out + "-val.npz";
}

namespace {

// One file: `episodes` episodes starting at `first`, with progress, saved to `path`.
Status CollectAndSave(const tasks::ManipLayout& layout, const actor::ManipEnvFactory& factory,
                      actor::ManipCollectOptions c, int first, int episodes,
                      const std::string& env_name, const std::string& path) {
  c.first_episode = first;
  c.episodes = episodes;
  logging::Progress progress("episodes", episodes);
  progress.set_unit("episodes");
  c.progress = [&](int done, int) { progress.Update(done); };
  perf::Stopwatch sw;
  DFC_ASSIGN_OR_RETURN(actor::ManipData data, actor::CollectManipData(layout, factory, c));
  progress.Finish();
  const double seconds = sw.Seconds();
  data.raw.env = env_name;
  if (data.buttons > 0) {
    data.raw.buttons = data.buttons;
    data.raw.button_states = std::move(data.button_states);
  }
  DFC_RETURN_IF_ERROR_CTX(replay::SaveOgbenchNpz(path, data.raw), "writing " + path);
  std::fprintf(stderr,
               "wrote %s: %lld stored steps in %.1f s (%.0f env steps/s, %lld subtasks%s)\n",
               path.c_str(), static_cast<long long>(data.raw.rows()), seconds,
               static_cast<double>(data.raw.rows()) / std::max(seconds, 1e-9),
               static_cast<long long>(data.subtasks),
               data.retried_episodes > 0
                   ? (", " + std::to_string(data.retried_episodes) + " episodes retried").c_str()
                   : "");
  return Status::Ok();
}

}  // namespace

Status GenerateManipData(const tasks::TaskInfo& task, const ManipGenerateOptions& g,
                         const std::string& out, const std::string& verb) {
  if (task.manip == nullptr) return Status::Error(task.name + " is not a manipulation task");
  const tasks::ManipLayout& layout = *task.manip;
  actor::ManipCollectOptions c;
  if (!g.kind.empty() && g.kind != "play" && g.kind != "noisy") {
    return Status::Error("--kind " + g.kind + " does not apply to " + task.name +
                         " (manipulation data: play or noisy)");
  }
  const bool noisy = g.kind.empty() ? task.data_kind == tasks::DataKind::kNoisy : g.kind == "noisy";
  c.kind = noisy ? actor::ManipDataKind::kNoisy : actor::ManipDataKind::kPlay;
  c.episode_steps = g.episode_steps > 0 ? g.episode_steps : 1001;
  c.seed = g.seed;
  c.threads = g.threads > 0 ? g.threads : UsableCores();
  const int episodes = g.episodes > 0 ? g.episodes : actor::OgbenchManipEpisodes(layout);
  const int val_episodes = g.val ? episodes / 10 : 0;
  // The data's own name: play or noisy as collected (a singletask name's dataset is its play one).
  std::string data_name = task.dataset_name;
  const std::string other = noisy ? "-play-" : "-noisy-";
  if (const auto at = data_name.find(other); at != std::string::npos) {
    data_name.replace(at, other.size(), noisy ? "-noisy-" : "-play-");
  }
  std::fprintf(stderr,
               "%s %s: %s data (%s oracle), %d + %d val episodes x %d steps, seed %llu, %d "
               "threads -> %s\n",
               verb.c_str(), data_name.c_str(), noisy ? "noisy" : "play", noisy ? "Markov" : "plan",
               episodes, val_episodes, c.episode_steps, static_cast<unsigned long long>(c.seed),
               c.threads, out.c_str());
  DFC_ASSIGN_OR_RETURN(actor::ManipEnvFactory factory,
                       actor::ManipCollectionEnvFactory(layout, c.episode_steps));
  DFC_RETURN_IF_ERROR(CollectAndSave(layout, factory, c, 0, episodes, data_name, out));
  if (val_episodes > 0) {
    DFC_RETURN_IF_ERROR(
        CollectAndSave(layout, factory, c, episodes, val_episodes, data_name, ValPath(out)));
  }
  return Status::Ok();
}

}  // namespace dfc::deploy
