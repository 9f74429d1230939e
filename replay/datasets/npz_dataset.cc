#include "replay/datasets/npz_dataset.h"

#include <cmath>
#include <optional>
#include <sstream>
#include <utility>

#include "common/column_row.h"
#include "common/columns.h"
#include "replay/datasets/column_keys.h"
#include "replay/datasets/npz.h"
#include "replay/datasets/shape_string.h"

namespace dfc::replay {
namespace {

// One array of the file as float32 rows.
struct Column {
  std::vector<float> values;
  std::int64_t rows = 0;
  int width = 1;
};

std::string KeyContext(const std::string& path, const std::string& key) {
  return path + ": key '" + key + "'";
}

std::string KeyList(const NpzReader& reader) {
  std::string s;
  for (const std::string& k : reader.keys()) s += (s.empty() ? "" : ", ") + k;
  return s.empty() ? "no arrays" : s;
}

// Reads `key` as float32. `matrix`: shape (N, width) with width >= 1, as observations are;
// otherwise one value per row, shape (N,) or (N, 1). Non-finite values are reported with their row
// in the file, which is more useful than the row after OGBench's reshuffling.
StatusOr<Column> ReadColumn(NpzReader& reader, const std::string& key, bool matrix,
                            const std::string& expected_shape) {
  const std::string context = KeyContext(reader.path(), key);
  DFC_ASSIGN_OR_RETURN(auto array, reader.Read(key));
  const std::vector<std::int64_t>& shape = array.shape;
  const bool rank_ok = matrix ? shape.size() == 2 && shape[1] >= 1
                              : shape.size() == 1 || (shape.size() == 2 && shape[1] == 1);
  if (!rank_ok) {
    return Status::Error(context + ": shape " + ShapeString(shape) + ", expected " +
                         expected_shape);
  }
  Column c;
  DFC_ASSIGN_OR_RETURN(c.values, ToFloat32(array, context));
  c.rows = shape[0];
  c.width = matrix ? static_cast<int>(shape[1]) : 1;
  for (std::size_t i = 0; i < c.values.size(); ++i) {
    if (!std::isfinite(c.values[i])) {
      std::ostringstream msg;
      msg << context << ": non-finite value (" << c.values[i] << ") at row " << i / c.width
          << "; the file is corrupt or was written with NaN/Inf";
      return Status::Error(msg.str());
    }
  }
  return c;
}

// Episode flags (and button states) must be 0 / 1 (any dtype); anything else means the column is
// not what we think.
Status CheckBinary(const std::string& path, const std::string& key, const Column& c) {
  for (std::size_t i = 0; i < c.values.size(); ++i) {
    if (c.values[i] != 0.0f && c.values[i] != 1.0f) {
      std::ostringstream msg;
      msg << KeyContext(path, key) << ": value " << c.values[i] << " at row " << i / c.width
          << ", expected 0 or 1";
      return Status::Error(msg.str());
    }
  }
  return Status::Ok();
}

Status CheckRows(const std::string& path, const std::string& key, const Column& c,
                 std::int64_t rows) {
  if (c.rows == rows) return Status::Ok();
  return Status::Error(KeyContext(path, key) + ": has " + std::to_string(c.rows) +
                       " rows but 'observations' has " + std::to_string(rows) +
                       "; every array must have the same first dimension (ragged file)");
}

Status RequireKeys(const NpzReader& reader, const std::vector<std::string>& keys,
                   const std::string& layout) {
  for (const std::string& key : keys) {
    if (!reader.Has(key)) {
      return Status::Error(KeyContext(reader.path(), key) + ": missing; " + layout +
                           " (the file has: " + KeyList(reader) + ")");
    }
  }
  return Status::Ok();
}

std::string BaseName(const std::string& path) {
  const std::size_t slash = path.rfind('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// OGBench names its files after the env: `<env>.npz` and `<env>-val.npz`.
std::optional<tasks::TaskInfo> TaskFromFileName(const std::string& path) {
  std::string name = BaseName(path);
  auto strip = [&name](const std::string& suffix) {
    if (name.size() > suffix.size() &&
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
      name.resize(name.size() - suffix.size());
    }
  };
  strip(".npz");
  strip("-val");
  StatusOr<tasks::TaskInfo> task = tasks::FindTask(name);
  if (!task.ok()) return std::nullopt;
  return std::move(task).value();
}

constexpr char kEnvKey[] = "dfc_env";

// The env a dfc-written file stores (OgbenchEpisodes::env), if any and if known.
StatusOr<std::optional<tasks::TaskInfo>> TaskStoredInFile(NpzReader& reader) {
  if (!reader.Has(kEnvKey)) return std::optional<tasks::TaskInfo>();
  DFC_ASSIGN_OR_RETURN(auto a, reader.Read(kEnvKey));
  if (a.dtype != "|u1" || a.shape.size() != 1) {
    return Status::Error(KeyContext(reader.path(), kEnvKey) +
                         ": expected the env's name as a 1-d "
                         "uint8 array, found dtype " +
                         a.dtype);
  }
  const std::string name(a.data.begin(), a.data.end());
  DFC_ASSIGN_OR_RETURN_CTX(auto task, tasks::FindTask(name),
                           KeyContext(reader.path(), kEnvKey) + ": names env '" + name + "'");
  return std::optional<tasks::TaskInfo>(std::move(task));
}

// The task to check against: the one given, else the one the file name names, else the one the
// file stores.
struct ResolvedTask {
  std::optional<tasks::TaskInfo> info;
  std::string inferred_from;  // empty when the caller gave the task
  std::string Describe() const {
    return "env '" + info->name + "'" +
           (inferred_from.empty() ? "" : " (inferred from " + inferred_from + ")");
  }
};

StatusOr<ResolvedTask> ResolveTask(NpzReader& reader, const tasks::TaskInfo* task) {
  ResolvedTask r;
  if (task != nullptr) {
    r.info = *task;
    return r;
  }
  r.info = TaskFromFileName(reader.path());
  if (r.info) {
    r.inferred_from = "the file name";
    return r;
  }
  DFC_ASSIGN_OR_RETURN(auto stored, TaskStoredInFile(reader));
  r.info = std::move(stored);
  if (r.info) r.inferred_from = "the file's dfc_env";
  return r;
}

Status CheckDim(const std::string& path, const std::string& key, const ResolvedTask& task,
                int file_dim, int task_dim, const char* dim_name) {
  if (task_dim <= 0 || file_dim == task_dim) return Status::Ok();
  return Status::Error(KeyContext(path, key) + ": has width " + std::to_string(file_dim) + " but " +
                       task.Describe() + " has " + dim_name + " " + std::to_string(task_dim) +
                       "; the file is for a different env");
}

Status CheckTaskDims(const std::string& path, const ResolvedTask& task, const Column& obs,
                     const Column& actions) {
  if (!task.info) return Status::Ok();
  DFC_RETURN_IF_ERROR(
      CheckDim(path, "observations", task, obs.width, task.info->obs_dim, "obs_dim"));
  return CheckDim(path, "actions", task, actions.width, task.info->action_dim, "action_dim");
}

// Reads the optional qpos / qvel of a file into `d` (all rows; the caller selects).
Status ReadOptionalMatrix(NpzReader& reader, const std::string& key, std::int64_t rows,
                          std::optional<Column>& out) {
  if (!reader.Has(key)) return Status::Ok();
  DFC_ASSIGN_OR_RETURN(auto c, ReadColumn(reader, key, true, "(N, " + key + "_dim)"));
  DFC_RETURN_IF_ERROR(CheckRows(reader.path(), key, c, rows));
  out = std::move(c);
  return Status::Ok();
}

void AppendRow(const Column& c, std::int64_t row, std::vector<float>& out) {
  const auto begin = c.values.begin() + row * c.width;
  out.insert(out.end(), begin, begin + c.width);
}

// Reads column `c` of a generic file under its key (column_keys.h), when the file has it, into
// `out`: a matrix for the columns of a width other than one, else one value per row; every column
// after observations must have its rows, and the episode flags must be 0 / 1.
Status ReadGenericColumn(NpzReader& reader, ColumnId c, bool matrix, const char* expected_shape,
                         std::optional<Column> (&out)[kNumStoredColumns]) {
  const char* key = ColumnKey(DatasetFormat::kGeneric, c);
  if (!reader.Has(key)) return Status::Ok();
  DFC_ASSIGN_OR_RETURN(auto column, ReadColumn(reader, key, matrix, expected_shape));
  if (c != ColumnId::observations) {
    DFC_RETURN_IF_ERROR(
        CheckRows(reader.path(), key, column, out[Index(ColumnId::observations)]->rows));
  }
  if (c == ColumnId::terminals || c == ColumnId::masks) {
    DFC_RETURN_IF_ERROR(CheckBinary(reader.path(), key, column));
  }
  out[Index(c)] = std::move(column);
  return Status::Ok();
}

StatusOr<Dataset> LoadGeneric(NpzReader& reader, const ResolvedTask& task) {
  const std::string& path = reader.path();
  DFC_RETURN_IF_ERROR(RequireKeys(reader, KeysOf(DatasetFormat::kGeneric, kGenericRequired),
                                  "the generic npz layout needs observations, actions, rewards, "
                                  "next_observations and terminals and/or masks"));
  if (!reader.Has("terminals") && !reader.Has("masks")) {
    return Status::Error(KeyContext(path, "masks") +
                         ": missing, and so is 'terminals'; the generic npz layout needs at least "
                         "one of them (the file has: " +
                         KeyList(reader) + ")");
  }
  // Every stored column the file has, in the list's order (observations first, so the others'
  // rows check against it).
  std::optional<Column> columns[kNumStoredColumns];
#define DFC_READ_NPZ_COLUMN(name, width)                                                  \
  DFC_RETURN_IF_ERROR(ReadGenericColumn(reader, ColumnId::name, !DFC_ROW_IS_VALUE(width), \
                                        DFC_COLUMN_SHAPE(width), columns));
  DFC_STORED_COLUMNS(DFC_READ_NPZ_COLUMN)
#undef DFC_READ_NPZ_COLUMN
  const Column& obs = *columns[Index(ColumnId::observations)];
  const Column& actions = *columns[Index(ColumnId::actions)];
  const Column& next = *columns[Index(ColumnId::next_observations)];
  const std::int64_t n = obs.rows;
  if (next.width != obs.width) {
    return Status::Error(KeyContext(path, "next_observations") + ": has width " +
                         std::to_string(next.width) + " but 'observations' has " +
                         std::to_string(obs.width));
  }
  DFC_RETURN_IF_ERROR(CheckTaskDims(path, task, obs, actions));

  Dataset d;
  d.format = "npz";
  d.obs_dim = obs.width;
  d.action_dim = actions.width;
  if (const auto& qpos = columns[Index(ColumnId::qpos)]) d.qpos_dim = qpos->width;
  if (const auto& qvel = columns[Index(ColumnId::qvel)]) d.qvel_dim = qvel->width;
#define DFC_TAKE_NPZ_COLUMN(name, width) \
  if (auto& c = columns[Index(ColumnId::name)]) d.name = std::move(c->values);
  DFC_STORED_COLUMNS(DFC_TAKE_NPZ_COLUMN)
#undef DFC_TAKE_NPZ_COLUMN

  // Derived columns: rules, not stored data.
  if (!columns[Index(ColumnId::terminals)]) {
    // FQL's boundary rule: a transition ends an episode when the next row does not continue it.
    d.terminals.assign(n, 0.0f);
    for (std::int64_t i = 0; i + 1 < n; ++i) {
      for (int j = 0; j < d.obs_dim; ++j) {
        if (d.observations[(i + 1) * d.obs_dim + j] != d.next_observations[i * d.obs_dim + j]) {
          d.terminals[i] = 1.0f;
          break;
        }
      }
    }
    if (n > 0) d.terminals[n - 1] = 1.0f;
  }
  if (!columns[Index(ColumnId::masks)]) {
    d.masks.resize(n);
    for (std::int64_t i = 0; i < n; ++i) d.masks[i] = 1.0f - d.terminals[i];
  }
  return d;
}

// The `button_states` the manipulation relabel of a scene with buttons reads: (N, buttons) of 0 / 1
// in any integer, bool or float dtype (OGBench's generator writes int64); none for the cubes.
StatusOr<std::optional<Column>> ReadButtonStates(NpzReader& reader, const ResolvedTask& task,
                                                 std::int64_t rows) {
  const tasks::ManipLayout& layout = *task.info->manip;
  const std::string& path = reader.path();
  if (layout.buttons == 0) return std::optional<Column>();
  const std::string expected = "(N, " + std::to_string(layout.buttons) + ")";
  if (!reader.Has(kOgbenchButtonStatesKey)) {
    return Status::Error(
        KeyContext(path, kOgbenchButtonStatesKey) + ": missing; " + task.Describe() +
        " is relabelled from each row's button states " + expected +
        " beside qpos, which OGBench's scene and puzzle files store: load such a file, or "
        "regenerate this one with `dfc dataset generate --env " +
        task.info->dataset_name + "` (the file has: " + KeyList(reader) + ")");
  }
  DFC_ASSIGN_OR_RETURN(auto c, ReadColumn(reader, kOgbenchButtonStatesKey, true, expected));
  DFC_RETURN_IF_ERROR(CheckRows(path, kOgbenchButtonStatesKey, c, rows));
  if (c.width != layout.buttons) {
    return Status::Error(KeyContext(path, kOgbenchButtonStatesKey) + ": has width " +
                         std::to_string(c.width) + " but " + task.Describe() + " has " +
                         std::to_string(layout.buttons) + " buttons, shape " + expected +
                         "; the file is for a different env: give the --env it was made for");
  }
  DFC_RETURN_IF_ERROR(CheckBinary(path, kOgbenchButtonStatesKey, c));
  return std::optional<Column>(std::move(c));
}

StatusOr<Dataset> LoadOgbench(NpzReader& reader, const ResolvedTask& task) {
  const std::string& path = reader.path();
  std::vector<std::string> required = KeysOf(DatasetFormat::kOgbench, kOgbenchRequired);
  required.emplace_back(kOgbenchTerminalsKey);
  DFC_RETURN_IF_ERROR(RequireKeys(
      reader, required,
      "an OGBench npz needs observations, actions, terminals and qpos (a generic npz needs "
      "observations, actions, rewards, next_observations and terminals and/or masks)"));
  // The relabel rule: the mazes' xy success, or the manipulation subtasks (from qpos and, for
  // scenes with buttons, button_states).
  const bool maze_relabel = task.info && task.info->success.has_value();
  const tasks::ManipSuccessRule* manip =
      task.info && task.info->manip_success ? &*task.info->manip_success : nullptr;
  const char* rewards_key = ColumnKey(DatasetFormat::kOgbench, ColumnId::rewards);
  const char* masks_key = ColumnKey(DatasetFormat::kOgbench, ColumnId::masks);
  const char* qpos_key = ColumnKey(DatasetFormat::kOgbench, ColumnId::qpos);
  const bool stored_rewards = reader.Has(rewards_key);
  // A labelled scene / puzzle file without button_states (an evaluation's trajectories, whose
  // rewards and masks are the env's, by the same rule) keeps its labels: the rule cannot be
  // applied without the states.
  if (manip != nullptr && manip->layout->buttons > 0 && !reader.Has(kOgbenchButtonStatesKey) &&
      stored_rewards && reader.Has(masks_key)) {
    manip = nullptr;
  }
  const bool relabel = maze_relabel || manip != nullptr;
  if (!relabel && !stored_rewards) {
    if (!task.info) {
      return Status::Error(KeyContext(path, rewards_key) +
                           ": missing, and the file name does not name a known env; give the env "
                           "(--env NAME, e.g. pointmaze-medium-navigate-singletask-task1-v0) to "
                           "relabel rewards and masks from qpos");
    }
    return Status::Error(KeyContext(path, rewards_key) + ": missing, and " + task.Describe() +
                         " has no OGBench success rule to relabel them from");
  }
  if (relabel && !reader.Has(qpos_key)) {
    return Status::Error(KeyContext(path, qpos_key) +
                         ": missing; it is needed to relabel rewards "
                         "and masks for " +
                         task.Describe() + " (the file has: " + KeyList(reader) +
                         "); OGBench's files and `dfc dataset generate --env " +
                         task.info->dataset_name + "` store it");
  }
  if (!relabel) {
    DFC_RETURN_IF_ERROR(RequireKeys(reader, {masks_key},
                                    "stored rewards need stored masks (or give --env to relabel "
                                    "both from qpos)"));
  }

  const char* obs_key = ColumnKey(DatasetFormat::kOgbench, ColumnId::observations);
  const char* actions_key = ColumnKey(DatasetFormat::kOgbench, ColumnId::actions);
  DFC_ASSIGN_OR_RETURN(auto obs, ReadColumn(reader, obs_key, true, DFC_COLUMN_SHAPE(obs)));
  const std::int64_t n = obs.rows;
  DFC_ASSIGN_OR_RETURN(auto actions,
                       ReadColumn(reader, actions_key, true, DFC_COLUMN_SHAPE(action)));
  DFC_RETURN_IF_ERROR(CheckRows(path, actions_key, actions, n));
  DFC_ASSIGN_OR_RETURN(auto stored_terminals,
                       ReadColumn(reader, kOgbenchTerminalsKey, false, DFC_COLUMN_SHAPE(one)));
  DFC_RETURN_IF_ERROR(CheckRows(path, kOgbenchTerminalsKey, stored_terminals, n));
  DFC_RETURN_IF_ERROR(CheckBinary(path, kOgbenchTerminalsKey, stored_terminals));
  DFC_RETURN_IF_ERROR(CheckTaskDims(path, task, obs, actions));
  std::optional<Column> qpos, qvel, rewards, masks;
  DFC_RETURN_IF_ERROR(ReadOptionalMatrix(reader, qpos_key, n, qpos));
  DFC_RETURN_IF_ERROR(
      ReadOptionalMatrix(reader, ColumnKey(DatasetFormat::kOgbench, ColumnId::qvel), n, qvel));
  std::optional<Column> buttons;
  if (manip != nullptr) {
    DFC_RETURN_IF_ERROR(
        CheckDim(path, qpos_key, task, qpos->width, task.info->qpos_dim, "qpos_dim"));
    DFC_ASSIGN_OR_RETURN(buttons, ReadButtonStates(reader, task, n));
  } else if (relabel) {
    const tasks::MazeSuccessRule& rule = *task.info->success;
    DFC_RETURN_IF_ERROR(
        CheckDim(path, qpos_key, task, qpos->width, task.info->qpos_dim, "qpos_dim"));
    if (qpos->width < rule.xy_offset + 2) {
      return Status::Error(KeyContext(path, qpos_key) + ": has width " +
                           std::to_string(qpos->width) + ", the success rule of " +
                           task.Describe() + " reads qpos[" + std::to_string(rule.xy_offset) +
                           ".." + std::to_string(rule.xy_offset + 1) + "]");
    }
  } else {
    for (const ColumnId column : {ColumnId::rewards, ColumnId::masks}) {
      const char* key = ColumnKey(DatasetFormat::kOgbench, column);
      DFC_ASSIGN_OR_RETURN(auto c, ReadColumn(reader, key, false, DFC_COLUMN_SHAPE(one)));
      DFC_RETURN_IF_ERROR(CheckRows(path, key, c, n));
      if (column == ColumnId::masks) DFC_RETURN_IF_ERROR(CheckBinary(path, key, c));
      (column == ColumnId::rewards ? rewards : masks) = std::move(c);
    }
  }
  const std::vector<float>& stored = stored_terminals.values;
  if (n > 0 && stored[n - 1] == 0.0f) {
    return Status::Error(KeyContext(path, kOgbenchTerminalsKey) + ": the last row (" +
                         std::to_string(n - 1) +
                         ") is 0; OGBench files end every episode with a row marked 1, so the file "
                         "looks cut mid-episode");
  }

  // Regular mode: a row marked terminal is the last stored step of its episode and has no stored
  // successor, so it is not a transition; every other row's successor is the next row, and it is
  // the trajectory's last transition exactly when that next row is the marked one.
  Dataset d;
  d.format = "ogbench_npz";
  d.obs_dim = obs.width;
  d.action_dim = actions.width;
  d.qpos_dim = qpos ? qpos->width : 0;
  d.qvel_dim = qvel ? qvel->width : 0;
  d.buttons = buttons ? buttons->width : 0;
  std::vector<std::int64_t> row_buttons(d.buttons);  // one row's states, as the rule takes them
  for (std::int64_t i = 0; i < n; ++i) {
    if (stored[i] != 0.0f) continue;
    AppendRow(obs, i, d.observations);
    AppendRow(obs, i + 1, d.next_observations);
    AppendRow(actions, i, d.actions);
    d.terminals.push_back(stored[i + 1]);
    if (qpos) AppendRow(*qpos, i, d.qpos);
    if (qvel) AppendRow(*qvel, i, d.qvel);
    if (manip != nullptr) {
      // As OGBench's relabel_dataset: the subtasks the row's own state (before the action)
      // satisfies, r = satisfied - subtasks, mask 0 once all are.
      for (int b = 0; b < d.buttons; ++b) {
        row_buttons[b] = static_cast<std::int64_t>(buttons->values[i * d.buttons + b]);
      }
      const int satisfied = manip->Satisfied(&qpos->values[i * qpos->width],
                                             d.buttons > 0 ? row_buttons.data() : nullptr);
      d.rewards.push_back(static_cast<float>(satisfied - manip->subtasks()));
      d.masks.push_back(satisfied == manip->subtasks() ? 0.0f : 1.0f);
    } else if (relabel) {
      // r(s), not r(s'): OGBench labels a transition by the state before the action.
      const bool success = task.info->success->Success(&qpos->values[i * qpos->width]);
      d.rewards.push_back(success ? 0.0f : -1.0f);
      d.masks.push_back(success ? 0.0f : 1.0f);
    } else {
      d.rewards.push_back(rewards->values[i]);
      d.masks.push_back(masks->values[i]);
    }
  }
  return d;
}

}  // namespace

StatusOr<Dataset> LoadNpzDataset(const std::string& path, const tasks::TaskInfo* task) {
  DFC_ASSIGN_OR_RETURN(auto reader, NpzReader::Open(path));
  DFC_ASSIGN_OR_RETURN(auto resolved, ResolveTask(reader, task));
  const bool generic = reader.Has(ColumnKey(DatasetFormat::kGeneric, ColumnId::rewards)) &&
                       reader.Has(ColumnKey(DatasetFormat::kGeneric, ColumnId::next_observations));
  DFC_ASSIGN_OR_RETURN(Dataset d,
                       generic ? LoadGeneric(reader, resolved) : LoadOgbench(reader, resolved));
  d.source = path;
  if (d.size() == 0) {
    return Status::Error(path + ": key 'observations': the file holds no transitions");
  }
  DFC_RETURN_IF_ERROR(d.Validate());
  d.ClipActions();
  return d;
}

Status SaveNpzDataset(const Dataset& d, const std::string& path, bool compress) {
  DFC_RETURN_IF_ERROR(d.Validate().WithContext("saving " + path));
  const std::int64_t n = d.size();
  // Every stored column under its generic key (column_keys.h), in the list's order; width-one
  // columns as vectors (N), the others (N, width); columns of width 0 are absent.
  const ColumnDims dims = d.Dims();
  std::vector<std::pair<std::string, NpyArray>> arrays;
#define DFC_NPZ_COLUMN(name, width)                                                     \
  if (dims.width > 0) {                                                                 \
    const auto w = static_cast<std::int64_t>(dims.width);                               \
    arrays.emplace_back(                                                                \
        ColumnKey(DatasetFormat::kGeneric, ColumnId::name),                             \
        MakeNpyF32(d.name, DFC_ROW_IS_VALUE(width) ? std::vector<std::int64_t>{n}       \
                                                   : std::vector<std::int64_t>{n, w})); \
  }
  DFC_STORED_COLUMNS(DFC_NPZ_COLUMN)
#undef DFC_NPZ_COLUMN
  return WriteNpz(path, arrays, compress);
}

Status SaveOgbenchNpz(const std::string& path, const OgbenchEpisodes& raw) {
  const std::int64_t n = raw.rows();
  auto check = [&](const char* key, const std::vector<float>& column, int dim) {
    if (static_cast<std::int64_t>(column.size()) == n * dim) return Status::Ok();
    return Status::Error("saving " + path + ": key '" + key + "' has " +
                         std::to_string(column.size()) + " values, expected " + std::to_string(n) +
                         " rows x " + std::to_string(dim));
  };
  if (raw.obs_dim <= 0 || raw.action_dim <= 0) {
    return Status::Error("saving " + path + ": obs_dim and action_dim must be positive");
  }
  // Keys from column_keys.h. The order is OGBench's (the raw flags after the actions, the labels
  // last), which the file's bytes follow, so it is spelled here rather than taken from the list.
  auto key = [](ColumnId c) { return ColumnKey(DatasetFormat::kOgbench, c); };
  DFC_RETURN_IF_ERROR(check(key(ColumnId::observations), raw.observations, raw.obs_dim));
  DFC_RETURN_IF_ERROR(check(key(ColumnId::actions), raw.actions, raw.action_dim));
  DFC_RETURN_IF_ERROR(check(key(ColumnId::qpos), raw.qpos, raw.qpos_dim));
  DFC_RETURN_IF_ERROR(check(key(ColumnId::qvel), raw.qvel, raw.qvel_dim));
  if (raw.buttons > 0 && static_cast<std::int64_t>(raw.button_states.size()) != n * raw.buttons) {
    return Status::Error("saving " + path + ": key '" + kOgbenchButtonStatesKey + "' has " +
                         std::to_string(raw.button_states.size()) + " values, expected " +
                         std::to_string(n) + " rows x " + std::to_string(raw.buttons) +
                         " buttons (call AppendButtonStates after each Append)");
  }
  if (raw.buttons == 0 && !raw.button_states.empty()) {
    return Status::Error("saving " + path + ": key '" + kOgbenchButtonStatesKey + "' has " +
                         std::to_string(raw.button_states.size()) +
                         " values but buttons is 0; set OgbenchEpisodes::buttons");
  }
  const bool labelled = !raw.rewards.empty() || !raw.masks.empty();
  if (labelled) {
    DFC_RETURN_IF_ERROR(check(key(ColumnId::rewards), raw.rewards, 1));
    DFC_RETURN_IF_ERROR(check(key(ColumnId::masks), raw.masks, 1));
  }
  std::vector<bool> terminals(raw.terminals.begin(), raw.terminals.end());
  std::vector<std::pair<std::string, NpyArray>> arrays = {
      {key(ColumnId::observations), MakeNpyF32(raw.observations, {n, raw.obs_dim})},
      {key(ColumnId::actions), MakeNpyF32(raw.actions, {n, raw.action_dim})},
      {kOgbenchTerminalsKey, MakeNpyBool(terminals, {n})},
  };
  if (raw.qpos_dim > 0) {
    arrays.emplace_back(key(ColumnId::qpos), MakeNpyF32(raw.qpos, {n, raw.qpos_dim}));
  }
  if (raw.qvel_dim > 0) {
    arrays.emplace_back(key(ColumnId::qvel), MakeNpyF32(raw.qvel, {n, raw.qvel_dim}));
  }
  if (raw.buttons > 0) {
    arrays.emplace_back(kOgbenchButtonStatesKey, MakeNpyI64(raw.button_states, {n, raw.buttons}));
  }
  if (labelled) {
    arrays.emplace_back(key(ColumnId::rewards), MakeNpyF32(raw.rewards, {n}));
    arrays.emplace_back(key(ColumnId::masks), MakeNpyF32(raw.masks, {n}));
  }
  if (!raw.env.empty()) {
    NpyArray env;
    env.dtype = "|u1";
    env.shape = {static_cast<std::int64_t>(raw.env.size())};
    env.data.assign(raw.env.begin(), raw.env.end());
    arrays.emplace_back(kEnvKey, std::move(env));
  }
  return WriteNpz(path, arrays, /*compress=*/true);
}

}  // namespace dfc::replay
