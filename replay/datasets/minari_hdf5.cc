#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <utility>

#include "replay/datasets/column_keys.h"
#include "replay/datasets/hdf5_dataset.h"
#include "replay/datasets/hdf5_internal.h"

namespace dfc::replay {
namespace hdf5_detail {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// Minari.

// Python's json writes inf / nan as bare Infinity / NaN (Box bounds often are), which strict JSON
// parsers reject. We only read types, shapes and counts, so those tokens become null.
std::string NullNonFinite(std::string text) {
  std::string out;
  out.reserve(text.size());
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      out += c;
      if (c == '\\' && i + 1 < text.size()) {
        out += text[++i];
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    if (c == '"') {
      in_string = true;
      out += c;
      continue;
    }
    bool replaced = false;
    for (const char* token : {"-Infinity", "Infinity", "NaN"}) {
      const std::size_t len = std::strlen(token);
      if (text.compare(i, len, token) == 0) {
        out += "null";
        i += len - 1;
        replaced = true;
        break;
      }
    }
    if (!replaced) out += c;
  }
  return out;
}

// Checks a serialized space (a JSON object, or a string holding one, as Minari stores them) is a
// Box, returning its shape's element count (-1 when it states no shape).
StatusOr<std::int64_t> BoxSize(const std::string& file, const std::string& key,
                               const nlohmann::json& value) {
  nlohmann::json space = value;
  if (space.is_string()) {
    space = nlohmann::json::parse(NullNonFinite(space.get<std::string>()), nullptr,
                                  /*allow_exceptions=*/false);
  }
  if (!space.is_object() || !space.contains("type") || !space["type"].is_string()) {
    return KeyError(file, key, "is not a serialized space (expected an object with \"type\")");
  }
  const std::string type = space["type"].get<std::string>();
  if (type != "Box") {
    return KeyError(file, key,
                    "is a " + type +
                        " space; only Box observations and actions are supported "
                        "(flatten Dict/Tuple spaces before export)");
  }
  if (!space.contains("shape") || !space["shape"].is_array()) return std::int64_t{-1};
  std::int64_t size = 1;
  for (const auto& d : space["shape"]) {
    if (!d.is_number_integer()) return KeyError(file, key, "has a non-integer shape entry");
    size *= d.get<std::int64_t>();
  }
  return size;
}

struct MinariMetadata {
  std::optional<std::int64_t> total_episodes;
  std::optional<std::int64_t> total_steps;
  std::int64_t observation_size = -1;
  std::int64_t action_size = -1;
};

StatusOr<MinariMetadata> ReadMinariMetadata(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Status::Error(path + ": cannot open for reading");
  std::stringstream text;
  text << in.rdbuf();
  nlohmann::json j = nlohmann::json::parse(NullNonFinite(text.str()), nullptr,
                                           /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) {
    return Status::Error(path + ": not valid JSON (expected Minari's metadata.json object)");
  }
  MinariMetadata meta;
  for (const char* key : {"total_episodes", "total_steps"}) {
    if (!j.contains(key)) continue;
    if (!j[key].is_number_integer()) return KeyError(path, key, "is not an integer");
    (std::string(key) == "total_episodes" ? meta.total_episodes : meta.total_steps) =
        j[key].get<std::int64_t>();
  }
  if (j.contains("data_format") && j["data_format"].is_string() &&
      j["data_format"].get<std::string>() != "hdf5") {
    return KeyError(path, "data_format",
                    "is \"" + j["data_format"].get<std::string>() +
                        "\"; only Minari's hdf5 backend is supported");
  }
  if (j.contains("observation_space")) {
    DFC_ASSIGN_OR_RETURN(auto size, BoxSize(path, "observation_space", j["observation_space"]));
    meta.observation_size = size;
  }
  if (j.contains("action_space")) {
    DFC_ASSIGN_OR_RETURN(auto size, BoxSize(path, "action_space", j["action_space"]));
    meta.action_size = size;
  }
  return meta;
}

// The episode_<k> groups at the root in numeric order of k (episode_10 after episode_9).
StatusOr<std::vector<std::pair<std::int64_t, std::string>>> MinariEpisodes(const Hdf5File& file) {
  DFC_ASSIGN_OR_RETURN(auto groups, file.ListGroups(""));
  std::vector<std::pair<std::int64_t, std::string>> episodes;
  static const std::string kPrefix = "episode_";
  for (const std::string& g : groups) {
    if (g.rfind(kPrefix, 0) != 0 || g.size() == kPrefix.size() || g.size() > kPrefix.size() + 18) {
      continue;
    }
    const std::string digits = g.substr(kPrefix.size());
    if (!std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) {
      continue;
    }
    episodes.emplace_back(std::stoll(digits), g);
  }
  std::sort(episodes.begin(), episodes.end());
  for (std::size_t i = 1; i < episodes.size(); ++i) {
    if (episodes[i].first == episodes[i - 1].first) {
      return KeyError(file.path(), episodes[i].second,
                      "has the same episode number as '" + episodes[i - 1].second + "'");
    }
  }
  return episodes;
}

bool LooksLikeMinari(const Hdf5File& file) {
  StatusOr<std::vector<std::pair<std::int64_t, std::string>>> episodes = MinariEpisodes(file);
  return episodes.ok() && !episodes->empty();
}

// `path` as given to LoadMinari -> main_data.hdf5.
StatusOr<std::string> ResolveMinariFile(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return Status::Error(path + ": no such file or directory");
  if (!fs::is_directory(path, ec)) return path;
  for (const fs::path& candidate :
       {fs::path(path) / "data" / "main_data.hdf5", fs::path(path) / "main_data.hdf5"}) {
    if (fs::exists(candidate, ec)) return candidate.string();
  }
  return Status::Error(path +
                       ": no data/main_data.hdf5 inside; expected a Minari dataset directory "
                       "written with the hdf5 backend (arrow/parquet are not supported)");
}

StatusOr<Dataset> LoadMinariFile(const Hdf5File& file, MinariLoadInfo* info) {
  MinariLoadInfo local;
  MinariLoadInfo& out = info != nullptr ? *info : local;
  out = MinariLoadInfo();

  std::optional<MinariMetadata> meta;
  const fs::path meta_path = fs::path(file.path()).parent_path() / "metadata.json";
  std::error_code ec;
  if (fs::exists(meta_path, ec)) {
    DFC_ASSIGN_OR_RETURN(auto m, ReadMinariMetadata(meta_path.string()));
    meta = std::move(m);
    out.had_metadata_json = true;
  }

  DFC_ASSIGN_OR_RETURN(auto episodes, MinariEpisodes(file));
  if (episodes.empty()) {
    return KeyError(file.path(), "episode_0",
                    "is missing; a Minari main_data.hdf5 holds groups episode_0, episode_1, ...");
  }

  Dataset d;
  d.source = file.path();
  d.format = "minari";
  for (const auto& [index, ep] : episodes) {
    (void)index;
    const std::string obs_key =
        ep + "/" + ColumnKey(DatasetFormat::kMinari, ColumnId::observations);
    const std::string act_key = ep + "/" + ColumnKey(DatasetFormat::kMinari, ColumnId::actions);
    for (const std::string& key : {obs_key, act_key}) {
      if (file.HasGroup(key)) {
        return KeyError(file.path(), key,
                        "is a group (a Dict or Tuple space); only Box observations and actions "
                        "are supported");
      }
    }
    DFC_ASSIGN_OR_RETURN(auto obs, ReadFinite(file, obs_key));
    DFC_RETURN_IF_ERROR(
        ExpectMatrix(file, obs_key, obs, "(T+1, obs_dim...)", /*allow_higher=*/true));
    DFC_ASSIGN_OR_RETURN(auto actions, ReadFinite(file, act_key));
    DFC_RETURN_IF_ERROR(
        ExpectMatrix(file, act_key, actions, "(T, action_dim...)", /*allow_higher=*/true));
    const std::int64_t steps = actions.rows();
    const int obs_dim = static_cast<int>(obs.width());
    const int action_dim = static_cast<int>(actions.width());
    if (d.obs_dim == 0) {
      d.obs_dim = obs_dim;
      d.action_dim = action_dim;
    } else if (obs_dim != d.obs_dim || action_dim != d.action_dim) {
      return KeyError(file.path(), obs_dim != d.obs_dim ? obs_key : act_key,
                      "has width " + std::to_string(obs_dim != d.obs_dim ? obs_dim : action_dim) +
                          " but earlier episodes have " +
                          std::to_string(obs_dim != d.obs_dim ? d.obs_dim : d.action_dim));
    }
    DFC_ASSIGN_OR_RETURN(auto stated, file.ReadIntAttribute(ep, "total_steps"));
    if (stated.has_value() && *stated != steps) {
      return KeyError(file.path(), act_key,
                      "has " + std::to_string(steps) +
                          " rows but the group's total_steps "
                          "attribute says " +
                          std::to_string(*stated));
    }

    // Per step: the rewards column and the raw flags the rules below read.
    std::vector<std::vector<float>> per_step;
    for (const char* name : {ColumnKey(DatasetFormat::kMinari, ColumnId::rewards),
                             kMinariTerminationsKey, kMinariTruncationsKey}) {
      const std::string key = ep + "/" + name;
      DFC_ASSIGN_OR_RETURN(auto a, ReadFinite(file, key));
      DFC_RETURN_IF_ERROR(SqueezeVector(file, key, a));
      DFC_RETURN_IF_ERROR(ExpectRows(file, key, a, steps, act_key));
      per_step.push_back(std::move(a.values));
    }
    const std::vector<float>& rewards = per_step[0];
    const std::vector<float>& terminations = per_step[1];

    std::int64_t count = steps;
    if (obs.rows() == steps) {
      // Minari #199: the final observation is missing, so the last step has no next state.
      count = std::max<std::int64_t>(0, steps - 1);
      ++out.short_episodes;
    } else if (obs.rows() != steps + 1) {
      return KeyError(file.path(), obs_key,
                      "has " + std::to_string(obs.rows()) + " rows but '" + act_key + "' has " +
                          std::to_string(steps) + "; expected T+1 = " + std::to_string(steps + 1) +
                          " observations (or T)");
    }
    // Derived: next observations are observations[1:], masks come from terminations, and each
    // episode's last kept transition is a boundary (docs/datasets.md, "Format conventions").
    for (std::int64_t t = 0; t < count; ++t) {
      AppendRow(d.observations, obs.values, t, obs_dim);
      AppendRow(d.next_observations, obs.values, t + 1, obs_dim);
      AppendRow(d.actions, actions.values, t, action_dim);
      d.rewards.push_back(rewards[t]);
      d.masks.push_back(terminations[t] != 0.0f ? 0.0f : 1.0f);
      d.terminals.push_back(t + 1 == count ? 1.0f : 0.0f);
    }
    ++out.episodes;
    out.steps += steps;
  }

  if (meta) {
    const std::string meta_file = meta_path.string();
    if (meta->total_episodes && *meta->total_episodes != out.episodes) {
      return KeyError(meta_file, "total_episodes",
                      "is " + std::to_string(*meta->total_episodes) + " but " + file.path() +
                          " holds " + std::to_string(out.episodes) +
                          " episode groups (incomplete download or mismatched files)");
    }
    if (meta->total_steps && *meta->total_steps != out.steps) {
      return KeyError(meta_file, "total_steps",
                      "is " + std::to_string(*meta->total_steps) + " but " + file.path() +
                          " holds " + std::to_string(out.steps) + " steps");
    }
    if (meta->observation_size >= 0 && meta->observation_size != d.obs_dim) {
      return KeyError(meta_file, "observation_space",
                      "has " + std::to_string(meta->observation_size) + " elements but " +
                          file.path() + " stores observations of width " +
                          std::to_string(d.obs_dim));
    }
    if (meta->action_size >= 0 && meta->action_size != d.action_dim) {
      return KeyError(meta_file, "action_space",
                      "has " + std::to_string(meta->action_size) + " elements but " + file.path() +
                          " stores actions of width " + std::to_string(d.action_dim));
    }
  }
  return Finish(std::move(d));
}

}  // namespace hdf5_detail

using namespace hdf5_detail;  // NOLINT: this file's own layout helpers
namespace fs = std::filesystem;

StatusOr<Dataset> LoadMinari(const std::string& path, MinariLoadInfo* info) {
  DFC_ASSIGN_OR_RETURN(auto resolved, ResolveMinariFile(path));
  DFC_ASSIGN_OR_RETURN(auto file, Hdf5File::OpenReadOnly(resolved));
  return LoadMinariFile(file, info);
}

Status SaveMinari(const MinariArrays& data, const std::string& directory) {
  const fs::path data_dir = fs::path(directory) / "data";
  std::error_code ec;
  fs::create_directories(data_dir, ec);
  if (ec) return Status::Error(data_dir.string() + ": cannot create directory: " + ec.message());
  const std::string h5_path = (data_dir / "main_data.hdf5").string();

  std::int64_t total_steps = 0;
  {
    DFC_ASSIGN_OR_RETURN(auto file, Hdf5File::Create(h5_path));
    for (std::size_t k = 0; k < data.episodes.size(); ++k) {
      const MinariEpisode& e = data.episodes[k];
      const std::string ep = "episode_" + std::to_string(k);
      auto key = [&ep](const char* name) { return ep + "/" + name; };
      const std::string obs_key = key(ColumnKey(DatasetFormat::kMinari, ColumnId::observations));
      const std::string actions_key = key(ColumnKey(DatasetFormat::kMinari, ColumnId::actions));
      const std::string rewards_key = key(ColumnKey(DatasetFormat::kMinari, ColumnId::rewards));
      const std::string terminations_key = key(kMinariTerminationsKey);
      const std::string truncations_key = key(kMinariTruncationsKey);
      const std::int64_t steps = static_cast<std::int64_t>(e.rewards.size());
      const std::int64_t obs_rows =
          data.obs_dim > 0 ? static_cast<std::int64_t>(e.observations.size()) / data.obs_dim : 0;
      DFC_RETURN_IF_ERROR(CheckSize(h5_path, obs_key, e.observations, obs_rows, data.obs_dim));
      DFC_RETURN_IF_ERROR(CheckSize(h5_path, actions_key, e.actions, steps, data.action_dim));
      DFC_RETURN_IF_ERROR(CheckSize(h5_path, terminations_key, e.terminations, steps, 1));
      DFC_RETURN_IF_ERROR(CheckSize(h5_path, truncations_key, e.truncations, steps, 1));
      DFC_RETURN_IF_ERROR(file.CreateGroup(ep));
      DFC_RETURN_IF_ERROR(file.WriteIntAttribute(ep, "id", static_cast<std::int64_t>(k)));
      DFC_RETURN_IF_ERROR(file.WriteIntAttribute(ep, "total_steps", steps));
      DFC_RETURN_IF_ERROR(file.Write(obs_key, {obs_rows, data.obs_dim}, e.observations));
      DFC_RETURN_IF_ERROR(file.Write(actions_key, {steps, data.action_dim}, e.actions));
      // Gymnasium rewards are Python floats, so Minari stores them as float64.
      DFC_RETURN_IF_ERROR(file.Write(rewards_key, {steps}, e.rewards, Hdf5StoredType::kFloat64));
      DFC_RETURN_IF_ERROR(
          file.Write(terminations_key, {steps}, e.terminations, Hdf5StoredType::kBool));
      DFC_RETURN_IF_ERROR(
          file.Write(truncations_key, {steps}, e.truncations, Hdf5StoredType::kBool));
      total_steps += steps;
    }
    DFC_RETURN_IF_ERROR(file.Close());
  }

  // Spaces are stored as JSON strings inside metadata.json, with Python's bare -Infinity /
  // Infinity for unbounded Box limits, as Minari writes them.
  auto box = [](int dim, const char* low, const char* high) {
    std::string lows, highs;
    for (int i = 0; i < dim; ++i) {
      lows += std::string(i ? ", " : "") + low;
      highs += std::string(i ? ", " : "") + high;
    }
    return "{\"type\": \"Box\", \"dtype\": \"float32\", \"shape\": [" + std::to_string(dim) +
           "], \"low\": [" + lows + "], \"high\": [" + highs + "]}";
  };
  nlohmann::json meta;
  meta["dataset_id"] = data.dataset_id;
  meta["total_episodes"] = static_cast<std::int64_t>(data.episodes.size());
  meta["total_steps"] = total_steps;
  meta["data_format"] = "hdf5";
  meta["observation_space"] = box(data.obs_dim, "-Infinity", "Infinity");
  meta["action_space"] = box(data.action_dim, "-1.0", "1.0");
  meta["minari_version"] = "0.5.0";
  const std::string meta_path = (data_dir / "metadata.json").string();
  std::ofstream out(meta_path);
  out << meta.dump(2) << "\n";
  out.close();
  if (!out) return Status::Error(meta_path + ": writing failed");
  return Status::Ok();
}

}  // namespace dfc::replay
