#include "replay/datasets/hdf5_dataset.h"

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

namespace dfc::replay {
namespace {

namespace fs = std::filesystem;

// Observations closer than this (L2) count as the same state, as FQL's d4rl_utils decides
// episode boundaries.
constexpr double kSameObservation = 1e-6;

Status KeyError(const std::string& file, const std::string& key, const std::string& what) {
  return Status::Error(file + ": key '" + key + "': " + what);
}

std::string ShapeString(const std::vector<std::int64_t>& shape) {
  std::ostringstream out;
  out << '(';
  for (std::size_t i = 0; i < shape.size(); ++i) out << (i ? ", " : "") << shape[i];
  if (shape.size() == 1) out << ',';
  out << ')';
  return out.str();
}

// Reads `key` as float32 and rejects NaN / Inf here, where the message can still name the stored
// key and row (after the D4RL reshuffle a bad last observation would surface as
// 'next_observations').
StatusOr<Hdf5Array> ReadFinite(const Hdf5File& file, const std::string& key) {
  DFC_ASSIGN_OR_RETURN(auto array, file.ReadFloat(key));
  const std::int64_t width = std::max<std::int64_t>(1, array.width());
  for (std::size_t i = 0; i < array.values.size(); ++i) {
    if (!std::isfinite(array.values[i])) {
      std::ostringstream msg;
      msg << "non-finite value (" << array.values[i] << ") at row " << i / width
          << "; expected finite numbers (fix or drop those rows)";
      return KeyError(file.path(), key, msg.str());
    }
  }
  return array;
}

// A per-row matrix: rank 2 (N, width), or with `allow_higher` any rank >= 1, flattened per row.
Status ExpectMatrix(const Hdf5File& file, const std::string& key, const Hdf5Array& array,
                    const char* expected, bool allow_higher = false) {
  const std::size_t rank = array.shape.size();
  const bool rank_ok = allow_higher ? rank >= 1 : rank == 2;
  if (!rank_ok) {
    return KeyError(file.path(), key,
                    "has shape " + ShapeString(array.shape) + ", expected " + expected);
  }
  if (rank >= 2 && array.width() <= 0) {
    return KeyError(
        file.path(), key,
        "has shape " + ShapeString(array.shape) + " (zero width), expected " + expected);
  }
  return Status::Ok();
}

// A per-row scalar: (N,), or (N, 1) which is squeezed to (N,) as D4RL's loader does.
Status SqueezeVector(const Hdf5File& file, const std::string& key, Hdf5Array& array) {
  if (array.shape.size() == 2 && array.shape[1] == 1) array.shape.pop_back();
  if (array.shape.size() != 1) {
    return KeyError(file.path(), key,
                    "has shape " + ShapeString(array.shape) + ", expected (N,) or (N, 1)");
  }
  return Status::Ok();
}

Status ExpectRows(const Hdf5File& file, const std::string& key, const Hdf5Array& array,
                  std::int64_t rows, const std::string& reference) {
  if (array.rows() != rows) {
    return KeyError(file.path(), key,
                    "has " + std::to_string(array.rows()) + " rows but '" + reference + "' has " +
                        std::to_string(rows) +
                        "; every per-step array needs the same first "
                        "dimension (ragged file)");
  }
  return Status::Ok();
}

Status CheckTaskDims(const std::string& file, const std::string& obs_key,
                     const std::string& action_key, int obs_dim, int action_dim,
                     const tasks::TaskInfo* task) {
  if (task == nullptr) return Status::Ok();
  if (task->obs_dim > 0 && obs_dim != task->obs_dim) {
    return KeyError(file, obs_key,
                    "has observation width " + std::to_string(obs_dim) + " but env '" + task->name +
                        "' expects obs_dim " + std::to_string(task->obs_dim) +
                        " (wrong file for this env?)");
  }
  if (task->action_dim > 0 && action_dim != task->action_dim) {
    return KeyError(file, action_key,
                    "has action width " + std::to_string(action_dim) + " but env '" + task->name +
                        "' expects action_dim " + std::to_string(task->action_dim) +
                        " (wrong file for this env?)");
  }
  return Status::Ok();
}

// The keys that must exist, with one error naming all that are missing and what the file has.
Status RequireKeys(const Hdf5File& file, const std::vector<Hdf5Entry>& entries,
                   const std::vector<std::string>& keys, const std::string& layout) {
  std::set<std::string> present;
  for (const Hdf5Entry& e : entries) present.insert(e.path);
  for (const std::string& key : keys) {
    if (present.count(key)) continue;
    std::string found;
    for (const Hdf5Entry& e : entries) found += (found.empty() ? "" : ", ") + e.path;
    std::string needed;
    for (const std::string& k : keys) needed += (needed.empty() ? "" : ", ") + k;
    return KeyError(file.path(), key,
                    "is missing; a " + layout + " file needs " + needed +
                        " (found: " + (found.empty() ? "no datasets" : found) + ")");
  }
  return Status::Ok();
}

bool Has(const std::vector<Hdf5Entry>& entries, const std::string& key) {
  return std::any_of(entries.begin(), entries.end(),
                     [&](const Hdf5Entry& e) { return e.path == key; });
}

double SquaredDistance(const float* a, const float* b, int n) {
  double s = 0;
  for (int i = 0; i < n; ++i) {
    const double d = static_cast<double>(a[i]) - b[i];
    s += d * d;
  }
  return s;
}

void AppendRow(std::vector<float>& out, const std::vector<float>& in, std::int64_t row, int width) {
  out.insert(out.end(), in.begin() + row * width, in.begin() + (row + 1) * width);
}

// Last checks every loader ends with: column sizes, finiteness, action clipping.
StatusOr<Dataset> Finish(Dataset d) {
  DFC_RETURN_IF_ERROR(d.Validate());
  d.ClipActions();
  return d;
}

// ---------------------------------------------------------------------------------------------
// Generic layout.

StatusOr<Dataset> LoadGeneric(const Hdf5File& file, const std::vector<Hdf5Entry>& entries,
                              const tasks::TaskInfo* task) {
  DFC_RETURN_IF_ERROR(RequireKeys(file, entries,
                                  {"observations", "actions", "rewards", "next_observations"},
                                  "generic HDF5 (hdf5)"));
  const bool has_masks = Has(entries, "masks");
  const bool has_terminals = Has(entries, "terminals");
  if (!has_masks && !has_terminals) {
    return KeyError(file.path(), "masks",
                    "is missing and so is 'terminals'; a generic HDF5 file needs at least one "
                    "of them");
  }
  DFC_ASSIGN_OR_RETURN(auto obs, ReadFinite(file, "observations"));
  DFC_RETURN_IF_ERROR(ExpectMatrix(file, "observations", obs, "(N, obs_dim)"));
  const std::int64_t n = obs.rows();
  StatusOr<Hdf5Array> actions = ReadFinite(file, "actions");
  if (!actions.ok()) return actions.status();
  DFC_RETURN_IF_ERROR(ExpectMatrix(file, "actions", *actions, "(N, action_dim)"));
  DFC_RETURN_IF_ERROR(ExpectRows(file, "actions", *actions, n, "observations"));
  DFC_ASSIGN_OR_RETURN(auto next, ReadFinite(file, "next_observations"));
  DFC_RETURN_IF_ERROR(ExpectMatrix(file, "next_observations", next, "(N, obs_dim)"));
  DFC_RETURN_IF_ERROR(ExpectRows(file, "next_observations", next, n, "observations"));
  if (next.width() != obs.width()) {
    return KeyError(file.path(), "next_observations",
                    "has width " + std::to_string(next.width()) + " but 'observations' has " +
                        std::to_string(obs.width()));
  }

  Dataset d;
  d.source = file.path();
  d.format = "hdf5";
  d.obs_dim = static_cast<int>(obs.width());
  d.action_dim = static_cast<int>(actions->width());
  DFC_RETURN_IF_ERROR(
      CheckTaskDims(file.path(), "observations", "actions", d.obs_dim, d.action_dim, task));

  auto read_vector = [&](const std::string& key) -> StatusOr<std::vector<float>> {
    DFC_ASSIGN_OR_RETURN(auto a, ReadFinite(file, key));
    DFC_RETURN_IF_ERROR(SqueezeVector(file, key, a));
    DFC_RETURN_IF_ERROR(ExpectRows(file, key, a, n, "observations"));
    return std::move(a.values);
  };
  StatusOr<std::vector<float>> rewards = read_vector("rewards");
  if (!rewards.ok()) return rewards.status();
  d.rewards = std::move(rewards).value();
  if (has_terminals) {
    DFC_ASSIGN_OR_RETURN(auto t, read_vector("terminals"));
    d.terminals = std::move(t);
  }
  if (has_masks) {
    DFC_ASSIGN_OR_RETURN(auto m, read_vector("masks"));
    d.masks = std::move(m);
  } else {
    d.masks.resize(n);
    for (std::int64_t i = 0; i < n; ++i) d.masks[i] = 1.0f - d.terminals[i];
  }
  if (!has_terminals) {
    // Boundary where the next row does not continue this transition; the last row always ends.
    d.terminals.resize(n);
    for (std::int64_t i = 0; i < n; ++i) {
      const bool last = i + 1 == n;
      d.terminals[i] = last || SquaredDistance(obs.values.data() + (i + 1) * d.obs_dim,
                                               next.values.data() + i * d.obs_dim,
                                               d.obs_dim) > kSameObservation * kSameObservation;
    }
  }
  for (const char* key : {"qpos", "qvel"}) {
    if (!Has(entries, key)) continue;
    DFC_ASSIGN_OR_RETURN(auto a, ReadFinite(file, key));
    DFC_RETURN_IF_ERROR(ExpectMatrix(file, key, a, "(N, dim)"));
    DFC_RETURN_IF_ERROR(ExpectRows(file, key, a, n, "observations"));
    if (std::string(key) == "qpos") {
      d.qpos_dim = static_cast<int>(a.width());
      d.qpos = std::move(a.values);
    } else {
      d.qvel_dim = static_cast<int>(a.width());
      d.qvel = std::move(a.values);
    }
  }
  d.observations = std::move(obs.values);
  d.actions = std::move(actions->values);
  d.next_observations = std::move(next.values);
  return Finish(std::move(d));
}

// ---------------------------------------------------------------------------------------------
// D4RL layout.

StatusOr<Dataset> LoadD4rl(const Hdf5File& file, const std::vector<Hdf5Entry>& entries,
                           const tasks::TaskInfo* task) {
  DFC_RETURN_IF_ERROR(RequireKeys(
      file, entries, {"observations", "actions", "rewards", "terminals"}, "D4RL (d4rl_hdf5)"));
  StatusOr<Hdf5Array> obs = ReadFinite(file, "observations");
  if (!obs.ok()) return obs.status();
  DFC_RETURN_IF_ERROR(ExpectMatrix(file, "observations", *obs, "(N, obs_dim)"));
  const std::int64_t n = obs->rows();
  const int obs_dim = static_cast<int>(obs->width());
  DFC_ASSIGN_OR_RETURN(auto actions, ReadFinite(file, "actions"));
  DFC_RETURN_IF_ERROR(ExpectMatrix(file, "actions", actions, "(N, action_dim)"));
  DFC_RETURN_IF_ERROR(ExpectRows(file, "actions", actions, n, "observations"));
  const int action_dim = static_cast<int>(actions.width());
  DFC_RETURN_IF_ERROR(
      CheckTaskDims(file.path(), "observations", "actions", obs_dim, action_dim, task));

  auto read_vector = [&](const std::string& key) -> StatusOr<Hdf5Array> {
    DFC_ASSIGN_OR_RETURN(auto a, ReadFinite(file, key));
    DFC_RETURN_IF_ERROR(SqueezeVector(file, key, a));
    DFC_RETURN_IF_ERROR(ExpectRows(file, key, a, n, "observations"));
    return a;
  };
  DFC_ASSIGN_OR_RETURN(auto rewards, read_vector("rewards"));
  DFC_ASSIGN_OR_RETURN(auto terminals, read_vector("terminals"));
  std::optional<Hdf5Array> timeouts;
  if (Has(entries, "timeouts")) {
    DFC_ASSIGN_OR_RETURN(auto t, read_vector("timeouts"));
    timeouts = std::move(t);
  }
  std::optional<Hdf5Array> qpos, qvel;
  for (const char* key : {"infos/qpos", "infos/qvel"}) {
    if (!Has(entries, key)) continue;
    DFC_ASSIGN_OR_RETURN(auto a, ReadFinite(file, key));
    DFC_RETURN_IF_ERROR(ExpectMatrix(file, key, a, "(N, dim)"));
    DFC_RETURN_IF_ERROR(ExpectRows(file, key, a, n, "observations"));
    (std::string(key) == "infos/qpos" ? qpos : qvel) = std::move(a);
  }
  // Other infos/* and metadata/* (policy weights, strings) are not transitions: left unread.

  const bool antmaze =
      task != nullptr
          ? task->family == tasks::Family::kD4rlAntmaze
          : fs::path(file.path()).filename().string().find("antmaze") != std::string::npos;
  // Without `timeouts`, qlearning_dataset counts steps against the env's limit; with no task we
  // know no limit and treat the file as having no time-limit ends.
  const int step_limit = task != nullptr ? task->max_episode_steps : 0;

  // d4rl.qlearning_dataset(terminate_on_end=False): rows i = 0..N-2, next obs = row i+1, a row
  // that is the final step of an episode by time limit is skipped (its successor row is the next
  // episode's reset). Reproduced with its quirk: after a terminal the counter restarts at 1, not
  // 0, because the kept row still increments it.
  std::vector<std::int64_t> kept;
  kept.reserve(std::max<std::int64_t>(0, n - 1));
  int episode_step = 0;
  for (std::int64_t i = 0; i + 1 < n; ++i) {
    const bool terminal = terminals.values[i] != 0.0f;
    const bool final_step =
        timeouts ? timeouts->values[i] != 0.0f : step_limit > 0 && episode_step == step_limit - 1;
    if (final_step) {
      episode_step = 0;
      continue;
    }
    if (terminal) episode_step = 0;
    kept.push_back(i);
    ++episode_step;
  }

  Dataset d;
  d.source = file.path();
  d.format = "d4rl_hdf5";
  d.obs_dim = obs_dim;
  d.action_dim = action_dim;
  d.qpos_dim = qpos ? static_cast<int>(qpos->width()) : 0;
  d.qvel_dim = qvel ? static_cast<int>(qvel->width()) : 0;
  const std::size_t m = kept.size();
  d.observations.reserve(m * obs_dim);
  d.next_observations.reserve(m * obs_dim);
  d.actions.reserve(m * action_dim);
  d.rewards.reserve(m);
  d.masks.reserve(m);
  d.terminals.reserve(m);
  for (std::size_t p = 0; p < m; ++p) {
    const std::int64_t i = kept[p];
    AppendRow(d.observations, obs->values, i, obs_dim);
    AppendRow(d.next_observations, obs->values, i + 1, obs_dim);
    AppendRow(d.actions, actions.values, i, action_dim);
    if (qpos) AppendRow(d.qpos, qpos->values, i, d.qpos_dim);
    if (qvel) AppendRow(d.qvel, qvel->values, i, d.qvel_dim);
    const bool terminal = terminals.values[i] != 0.0f;
    // FQL: antmaze rewards are shifted to -1 per step / 0 at the goal.
    d.rewards.push_back(antmaze ? rewards.values[i] - 1.0f : rewards.values[i]);
    d.masks.push_back(terminal ? 0.0f : 1.0f);
    // Boundary: the next kept row does not start at this transition's next observation (a
    // skipped timeout row or a reset after a terminal); the last kept transition always ends an
    // episode. Antmaze terminals mark goal hits that do not end the episode in the data, so
    // there only the mismatch counts; elsewhere a terminal also ends the episode.
    bool boundary = p + 1 == m;
    if (!boundary) {
      boundary = SquaredDistance(obs->values.data() + kept[p + 1] * obs_dim,
                                 obs->values.data() + (i + 1) * obs_dim,
                                 obs_dim) > kSameObservation * kSameObservation;
    }
    if (!antmaze && terminal) boundary = true;
    d.terminals.push_back(boundary ? 1.0f : 0.0f);
  }
  return Finish(std::move(d));
}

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
    const std::string obs_key = ep + "/observations";
    const std::string act_key = ep + "/actions";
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

    std::vector<std::vector<float>> per_step;
    for (const char* name : {"rewards", "terminations", "truncations"}) {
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

// ---------------------------------------------------------------------------------------------
// Writing.

Status CheckSize(const std::string& path, const std::string& key, const std::vector<float>& v,
                 std::int64_t rows, int width) {
  if (static_cast<std::int64_t>(v.size()) != rows * width) {
    return KeyError(path, key,
                    "given " + std::to_string(v.size()) + " values, expected " +
                        std::to_string(rows) + " x " + std::to_string(width));
  }
  return Status::Ok();
}

Status FsyncPath(const std::string& path, bool directory) {
  const int fd = ::open(path.c_str(), directory ? O_RDONLY | O_DIRECTORY : O_RDONLY);
  if (fd < 0) return Status::Error(path + ": cannot open for fsync: " + std::strerror(errno));
  const bool ok = ::fsync(fd) == 0;
  const int err = errno;
  ::close(fd);
  if (!ok) return Status::Error(path + ": fsync failed: " + std::strerror(err));
  return Status::Ok();
}

Status WriteGeneric(const Dataset& d, const std::string& path) {
  const std::int64_t n = d.size();
  DFC_ASSIGN_OR_RETURN(auto file, Hdf5File::Create(path));
  DFC_RETURN_IF_ERROR(file.Write("observations", {n, d.obs_dim}, d.observations));
  DFC_RETURN_IF_ERROR(file.Write("actions", {n, d.action_dim}, d.actions));
  DFC_RETURN_IF_ERROR(file.Write("rewards", {n}, d.rewards));
  DFC_RETURN_IF_ERROR(file.Write("next_observations", {n, d.obs_dim}, d.next_observations));
  DFC_RETURN_IF_ERROR(file.Write("masks", {n}, d.masks));
  DFC_RETURN_IF_ERROR(file.Write("terminals", {n}, d.terminals));
  if (d.qpos_dim > 0) DFC_RETURN_IF_ERROR(file.Write("qpos", {n, d.qpos_dim}, d.qpos));
  if (d.qvel_dim > 0) DFC_RETURN_IF_ERROR(file.Write("qvel", {n, d.qvel_dim}, d.qvel));
  return file.Close();
}

}  // namespace

StatusOr<Dataset> LoadHdf5Dataset(const std::string& path, const tasks::TaskInfo* task,
                                  MinariLoadInfo* minari_info) {
  DFC_ASSIGN_OR_RETURN(auto file, Hdf5File::OpenReadOnly(path));
  if (LooksLikeMinari(file)) {
    DFC_ASSIGN_OR_RETURN(auto d, LoadMinariFile(file, minari_info));
    DFC_RETURN_IF_ERROR(CheckTaskDims(path, "episode_*/observations", "episode_*/actions",
                                      d.obs_dim, d.action_dim, task));
    return d;
  }
  DFC_ASSIGN_OR_RETURN(auto entries, file.ListDatasets());
  if (Has(entries, "next_observations") && Has(entries, "rewards")) {
    return LoadGeneric(file, entries, task);
  }
  return LoadD4rl(file, entries, task);
}

StatusOr<Dataset> LoadMinari(const std::string& path, MinariLoadInfo* info) {
  DFC_ASSIGN_OR_RETURN(auto resolved, ResolveMinariFile(path));
  DFC_ASSIGN_OR_RETURN(auto file, Hdf5File::OpenReadOnly(resolved));
  return LoadMinariFile(file, info);
}

Status SaveHdf5Dataset(const Dataset& d, const std::string& path) {
  const std::int64_t n = d.size();
  DFC_RETURN_IF_ERROR(CheckSize(path, "observations", d.observations, n, d.obs_dim));
  DFC_RETURN_IF_ERROR(CheckSize(path, "actions", d.actions, n, d.action_dim));
  DFC_RETURN_IF_ERROR(CheckSize(path, "next_observations", d.next_observations, n, d.obs_dim));
  DFC_RETURN_IF_ERROR(CheckSize(path, "masks", d.masks, n, 1));
  DFC_RETURN_IF_ERROR(CheckSize(path, "terminals", d.terminals, n, 1));
  if (d.qpos_dim > 0) DFC_RETURN_IF_ERROR(CheckSize(path, "qpos", d.qpos, n, d.qpos_dim));
  if (d.qvel_dim > 0) DFC_RETURN_IF_ERROR(CheckSize(path, "qvel", d.qvel, n, d.qvel_dim));

  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  Status s = WriteGeneric(d, tmp);
  if (s.ok()) s = FsyncPath(tmp, /*directory=*/false);
  if (s.ok() && std::rename(tmp.c_str(), path.c_str()) != 0) {
    s = Status::Error(path + ": renaming " + tmp + " into place failed: " + std::strerror(errno));
  }
  if (!s.ok()) {
    std::remove(tmp.c_str());
    return s;
  }
  // The rename itself is durable once the directory entry is synced.
  std::string dir = fs::path(path).parent_path().string();
  return FsyncPath(dir.empty() ? "." : dir, /*directory=*/true);
}

Status SaveD4rlHdf5(const D4rlArrays& data, const std::string& path,
                    const D4rlWriteOptions& options) {
  const std::int64_t n =
      data.obs_dim > 0 ? static_cast<std::int64_t>(data.observations.size()) / data.obs_dim : 0;
  DFC_RETURN_IF_ERROR(CheckSize(path, "observations", data.observations, n, data.obs_dim));
  DFC_RETURN_IF_ERROR(CheckSize(path, "actions", data.actions, n, data.action_dim));
  DFC_RETURN_IF_ERROR(CheckSize(path, "rewards", data.rewards, n, 1));
  DFC_RETURN_IF_ERROR(CheckSize(path, "terminals", data.terminals, n, 1));
  if (!data.timeouts.empty()) {
    DFC_RETURN_IF_ERROR(CheckSize(path, "timeouts", data.timeouts, n, 1));
  }
  if (data.qpos_dim > 0) {
    DFC_RETURN_IF_ERROR(CheckSize(path, "infos/qpos", data.qpos, n, data.qpos_dim));
  }
  if (data.qvel_dim > 0) {
    DFC_RETURN_IF_ERROR(CheckSize(path, "infos/qvel", data.qvel, n, data.qvel_dim));
  }
  DFC_ASSIGN_OR_RETURN(auto file, Hdf5File::Create(path));
  auto shape1 = [n](bool column) {
    return column ? std::vector<std::int64_t>{n, 1} : std::vector<std::int64_t>{n};
  };
  DFC_RETURN_IF_ERROR(file.Write("observations", {n, data.obs_dim}, data.observations));
  DFC_RETURN_IF_ERROR(file.Write("actions", {n, data.action_dim}, data.actions));
  DFC_RETURN_IF_ERROR(
      file.Write("rewards", shape1(options.column_rewards), data.rewards, options.rewards_type));
  DFC_RETURN_IF_ERROR(file.Write("terminals", shape1(options.column_terminals), data.terminals,
                                 options.terminals_type));
  if (!data.timeouts.empty()) {
    DFC_RETURN_IF_ERROR(file.Write("timeouts", {n}, data.timeouts, options.timeouts_type));
  }
  if (data.qpos_dim > 0) {
    DFC_RETURN_IF_ERROR(file.Write("infos/qpos", {n, data.qpos_dim}, data.qpos));
  }
  if (data.qvel_dim > 0) {
    DFC_RETURN_IF_ERROR(file.Write("infos/qvel", {n, data.qvel_dim}, data.qvel));
  }
  for (const auto& [key, values] : options.extra_infos) {
    if (n == 0 || values.size() % n != 0) {
      return KeyError(path, "infos/" + key,
                      "given " + std::to_string(values.size()) + " values, not a multiple of " +
                          std::to_string(n) + " rows");
    }
    const std::int64_t width = static_cast<std::int64_t>(values.size()) / n;
    DFC_RETURN_IF_ERROR(file.Write("infos/" + key, {n, width}, values));
  }
  for (const auto& [key, text] : options.metadata_strings) {
    DFC_RETURN_IF_ERROR(file.WriteString("metadata/" + key, text));
  }
  return file.Close();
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
      const std::int64_t steps = static_cast<std::int64_t>(e.rewards.size());
      const std::int64_t obs_rows =
          data.obs_dim > 0 ? static_cast<std::int64_t>(e.observations.size()) / data.obs_dim : 0;
      DFC_RETURN_IF_ERROR(
          CheckSize(h5_path, ep + "/observations", e.observations, obs_rows, data.obs_dim));
      DFC_RETURN_IF_ERROR(CheckSize(h5_path, ep + "/actions", e.actions, steps, data.action_dim));
      DFC_RETURN_IF_ERROR(CheckSize(h5_path, ep + "/terminations", e.terminations, steps, 1));
      DFC_RETURN_IF_ERROR(CheckSize(h5_path, ep + "/truncations", e.truncations, steps, 1));
      DFC_RETURN_IF_ERROR(file.CreateGroup(ep));
      DFC_RETURN_IF_ERROR(file.WriteIntAttribute(ep, "id", static_cast<std::int64_t>(k)));
      DFC_RETURN_IF_ERROR(file.WriteIntAttribute(ep, "total_steps", steps));
      DFC_RETURN_IF_ERROR(
          file.Write(ep + "/observations", {obs_rows, data.obs_dim}, e.observations));
      DFC_RETURN_IF_ERROR(file.Write(ep + "/actions", {steps, data.action_dim}, e.actions));
      // Gymnasium rewards are Python floats, so Minari stores them as float64.
      DFC_RETURN_IF_ERROR(
          file.Write(ep + "/rewards", {steps}, e.rewards, Hdf5StoredType::kFloat64));
      DFC_RETURN_IF_ERROR(
          file.Write(ep + "/terminations", {steps}, e.terminations, Hdf5StoredType::kBool));
      DFC_RETURN_IF_ERROR(
          file.Write(ep + "/truncations", {steps}, e.truncations, Hdf5StoredType::kBool));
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
