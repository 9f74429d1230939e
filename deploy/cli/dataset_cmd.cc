#include "deploy/cli/dataset_cmd.h"

#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "common/perf/stats.h"
#include "deploy/cli/command.h"
#include "deploy/cli/generate_cmd.h"
#include "replay/dataset_stats.h"
#include "replay/datasets/load.h"
#include "replay/datasets/npy.h"
#include "replay/datasets/npz.h"

namespace dfc::deploy {
namespace {

struct InfoOptions {
  std::string file;
  std::string env;
  bool json = false;
};

struct ConvertOptions {
  std::string file;
  std::string to;
  std::string env;
};

nlohmann::json MomentsJson(const replay::Moments& m) {
  return {{"mean", m.mean}, {"std", m.std}, {"min", m.min}, {"max", m.max}};
}

int Fail(const char* sub, const std::string& message) {
  return deploy::Fail(std::string("dataset ") + sub, message);
}

// What an .npz file holds when it cannot be loaded as a dataset (no rewards and no env to
// relabel them, say): every key's dtype and shape, its rows and episodes, and what was not
// computed and why. Exit 0 when the file's structure is readable; 1 when it is not an npz.
int NpzStructure(const InfoOptions& o, const std::string& why) {
  auto reader = replay::NpzReader::Open(o.file);
  if (!reader.ok()) return Fail("info", why);
  nlohmann::json keys = nlohmann::json::object();
  std::int64_t rows = -1, episodes = -1, obs_dim = -1, action_dim = -1;
  for (const std::string& key : reader->keys()) {
    auto a = reader->Read(key);
    if (!a.ok()) return Fail("info", a.status().message());
    keys[key] = {{"dtype", a->dtype}, {"shape", a->shape}};
    const std::int64_t width = a->shape.size() > 1 ? a->shape[1] : 1;
    if (key == "observations" && !a->shape.empty()) {
      rows = a->shape[0];
      obs_dim = width;
    }
    if (key == "actions") action_dim = width;
    if (key == "terminals") {
      auto t = replay::ToFloat32(*a, o.file + ": key 'terminals'");
      if (!t.ok()) return Fail("info", t.status().message());
      episodes = 0;
      for (float v : *t) episodes += v != 0;
    }
  }
  if (o.json) {
    std::cout << nlohmann::json{{"file", o.file},
                                {"structure_only", true},
                                {"keys", keys},
                                {"rows", rows},
                                {"episodes", episodes},
                                {"obs_dim", obs_dim},
                                {"action_dim", action_dim},
                                {"not_computed", {"rewards", "masks", "returns", "success"}},
                                {"reason", why}}
                     .dump()
              << std::endl;
    return 0;
  }
  std::printf("file          %s (its structure only; it does not load as a dataset as is)\n",
              o.file.c_str());
  for (const auto& [key, k] : keys.items()) {
    std::printf("key           %-16s %s %s\n", key.c_str(), k["dtype"].get<std::string>().c_str(),
                k["shape"].dump().c_str());
  }
  std::printf("rows          %lld stored steps, %lld episodes (terminals set)\n",
              static_cast<long long>(rows), static_cast<long long>(episodes));
  std::printf("dims          obs %lld, action %lld\n", static_cast<long long>(obs_dim),
              static_cast<long long>(action_dim));
  std::printf("not computed  rewards, masks, returns, success: %s\n", why.c_str());
  return 0;
}

int RunInfo(const InfoOptions& o) {
  if (!o.json) std::fprintf(stderr, "loading %s ...\n", o.file.c_str());
  auto loaded = replay::LoadDataset(o.file, o.env);
  if (!loaded.ok()) {
    // A file that only lacks what relabelling needs still has a structure worth showing.
    const std::string& why = loaded.status().message();
    const bool unlabelled = why.find("key 'rewards': missing") != std::string::npos;
    if (unlabelled) return NpzStructure(o, why);
    return Fail("info", why);
  }
  const replay::Dataset& d = *loaded;
  const replay::DatasetStats s = replay::ComputeStats(d);
  if (o.json) {
    nlohmann::json j = {{"file", o.file},
                        {"format", d.format},
                        {"transitions", s.transitions},
                        {"episodes", s.episodes},
                        {"obs_dim", d.obs_dim},
                        {"action_dim", d.action_dim},
                        {"qpos_dim", d.qpos_dim},
                        {"qvel_dim", d.qvel_dim},
                        {"buttons", d.buttons},
                        {"reward", MomentsJson(s.reward)},
                        {"return", MomentsJson(s.episode_return)},
                        {"episode_length", MomentsJson(s.episode_length)},
                        {"mask_mean", s.mask_mean},
                        {"success_fraction", s.success_fraction},
                        {"action_abs_max", s.action_abs_max},
                        {"finite", true}};
    if (!o.env.empty()) j["env"] = o.env;
    std::cout << j.dump() << std::endl;
    return 0;
  }
  std::printf("file          %s\n", o.file.c_str());
  std::printf("format        %s\n", d.format.c_str());
  std::printf("transitions   %lld\n", static_cast<long long>(s.transitions));
  std::printf("episodes      %lld (length mean %.1f, min %.0f, max %.0f)\n",
              static_cast<long long>(s.episodes), s.episode_length.mean, s.episode_length.min,
              s.episode_length.max);
  std::printf("dims          obs %d, action %d, qpos %d, qvel %d", d.obs_dim, d.action_dim,
              d.qpos_dim, d.qvel_dim);
  // A scene / puzzle file's relabel read its button states too.
  if (d.buttons > 0) std::printf(", button_states %d", d.buttons);
  std::printf("\n");
  std::printf("reward        mean %.4g  std %.4g  min %.4g  max %.4g\n", s.reward.mean,
              s.reward.std, s.reward.min, s.reward.max);
  std::printf("return        mean %.4g  std %.4g  min %.4g  max %.4g (per episode, undiscounted)\n",
              s.episode_return.mean, s.episode_return.std, s.episode_return.min,
              s.episode_return.max);
  std::printf("mask mean     %.4f\n", s.mask_mean);
  std::printf("success       %.1f%% of episodes reach a terminal state (mask 0)\n",
              100.0 * s.success_fraction);
  std::printf("actions       |a| <= %.6f (clipped to 1 - 1e-5)\n", s.action_abs_max);
  std::printf("values        all finite (checked)\n");
  return 0;
}

int RunConvert(const ConvertOptions& o) {
  std::fprintf(stderr, "loading %s ...\n", o.file.c_str());
  perf::Stopwatch sw;
  auto loaded = replay::LoadDataset(o.file, o.env);
  if (!loaded.ok()) return Fail("convert", loaded.status().message());
  std::fprintf(stderr, "loaded %lld transitions (%s) in %.2f s; writing %s ...\n",
               static_cast<long long>(loaded->size()), loaded->format.c_str(), sw.Seconds(),
               o.to.c_str());
  perf::Stopwatch write;
  const Status s = replay::SaveDataset(*loaded, o.to);
  if (!s.ok()) return Fail("convert", s.message());
  std::fprintf(stderr, "wrote %s in %.2f s\n", o.to.c_str(), write.Seconds());
  return 0;
}

}  // namespace

void AddDatasetCommands(CLI::App& app) {
  CLI::App* dataset = app.add_subcommand(
      "dataset",
      "Generate, inspect and convert offline datasets (D4RL HDF5, OGBench npz, Minari, "
      "generic npz / HDF5, dfc snapshots)");
  dataset->require_subcommand(1);
  AddDatasetGenerateCommand(*dataset);

  auto info = std::make_shared<InfoOptions>();
  CLI::App* info_cmd = dataset->add_subcommand(
      "info",
      "Format, transitions, episodes, dims, reward / return statistics, mask mean, success "
      "fraction; refuses files with NaN/Inf, missing keys or ragged columns");
  info_cmd->add_option("file", info->file, "Dataset file, or a Minari dataset directory")
      ->required();
  info_cmd->add_option(
      "--env", info->env,
      "Check the file against this env (dims; OGBench: relabel rewards/masks "
      "with its success rule), e.g. pointmaze-medium-navigate-singletask-task1-v0");
  info_cmd->add_flag("--json", info->json,
                     "One JSON object: format, transitions, episodes, obs_dim, action_dim, ...");
  OnRun(info_cmd, [info] { return RunInfo(*info); });

  auto convert = std::make_shared<ConvertOptions>();
  CLI::App* convert_cmd = dataset->add_subcommand(
      "convert",
      "Rewrite a dataset as generic npz, generic HDF5 or a dfc snapshot (the transitions "
      "as dfc loaded them: next observations, masks and episode boundaries explicit)");
  convert_cmd->add_option("file", convert->file, "Input dataset file or Minari directory")
      ->required();
  convert_cmd
      ->add_option("--to", convert->to,
                   std::string("Output file; its extension picks the format: ") +
                       replay::SaveExtensionsHelp())
      ->required();
  convert_cmd->add_option("--env", convert->env, "Env to check / relabel the input with");
  OnRun(convert_cmd, [convert] { return RunConvert(*convert); });
}

}  // namespace dfc::deploy
