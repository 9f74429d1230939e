// Each format's key for each stored column (common/columns.h's DFC_STORED_COLUMNS), in one
// table: the loaders and writers look a column's key up here instead of spelling it. Null where
// the format does not store the column and its loader derives it (docs/datasets.md, "Format
// conventions"):
//   generic npz / HDF5 (and dfc's snapshots): every column under its own name
//   D4RL HDF5:   next_observations is the following row; masks and terminals come from the
//                file's `terminals` (terminated) and `timeouts`, so neither has a key here
//   OGBench npz: next_observations is the following row; `terminals` there marks the last
//                stored step, not a transition's end, and rewards / masks are relabelled when the
//                file has none (the keys below are those of a labelled file)
//   Minari:      per episode group; next_observations is observations[1:], masks come from
//                `terminations`, terminals from terminations and truncations; no state columns
// Order is the list's (static_asserts below check count and names). Below the table: each
// format's required columns, and the raw arrays (episode flags) that are no column of the list.
// Constants; thread-safe.
#pragma once

#include <iterator>
#include <string>
#include <vector>

#include "common/column_row.h"
#include "common/columns.h"

namespace dfc::replay {

enum class DatasetFormat : int { kGeneric, kD4rl, kOgbench, kMinari };

struct ColumnKeys {
  const char* column;  // the list's name, which the generic formats use as their key
  const char* d4rl;
  const char* ogbench;
  const char* minari;
};

// clang-format off
inline constexpr ColumnKeys kColumnKeys[] = {
    //  column               D4RL HDF5       OGBench npz     Minari
    {"observations",       "observations", "observations", "observations"},
    {"actions",            "actions",      "actions",      "actions"},
    {"rewards",            "rewards",      "rewards",      "rewards"},
    {"next_observations",  nullptr,        nullptr,        nullptr},
    {"masks",              nullptr,        "masks",        nullptr},
#ifdef DFC_TEST_EXTRA_COLUMN
    {"test_extra",         nullptr,        nullptr,        nullptr},
#endif
    {"terminals",          nullptr,        nullptr,        nullptr},
    {"qpos",               "infos/qpos",   "qpos",         nullptr},
    {"qvel",               "infos/qvel",   "qvel",         nullptr},
};
// clang-format on
static_assert(std::size(kColumnKeys) == kNumStoredColumns,
              "kColumnKeys needs one line per column of DFC_STORED_COLUMNS (common/columns.h)");

constexpr bool SameName(const char* a, const char* b) {
  while (*a != '\0' && *a == *b) ++a, ++b;
  return *a == *b;
}
constexpr bool KeysFollowTheList() {
  for (int c = 0; c < kNumStoredColumns; ++c) {
    if (!SameName(kColumnKeys[c].column, kColumnNames[c])) return false;
  }
  return true;
}
static_assert(KeysFollowTheList(),
              "kColumnKeys' lines must follow DFC_STORED_COLUMNS' order (common/columns.h)");

// The key of column `c` in `format`, or null when the format does not store it.
constexpr const char* ColumnKey(DatasetFormat format, ColumnId c) {
  const ColumnKeys& k = kColumnKeys[Index(c)];
  switch (format) {
    case DatasetFormat::kGeneric:
      return k.column;
    case DatasetFormat::kD4rl:
      return k.d4rl;
    case DatasetFormat::kOgbench:
      return k.ogbench;
    case DatasetFormat::kMinari:
      return k.minari;
  }
  return nullptr;
}

// The columns a format's reader refuses a file without (docs/datasets.md, "Format conventions").
// The others are optional (qpos, qvel) or derived by a rule in the loader (masks from terminals,
// terminals from the shift, next observations from the following row); a generic file needs
// terminals and / or masks, a rule its loaders check themselves.
inline constexpr ColumnId kGenericRequired[] = {ColumnId::observations, ColumnId::actions,
                                                ColumnId::rewards, ColumnId::next_observations};
inline constexpr ColumnId kD4rlRequired[] = {ColumnId::observations, ColumnId::actions,
                                             ColumnId::rewards};
inline constexpr ColumnId kOgbenchRequired[] = {ColumnId::observations, ColumnId::actions};

// The keys of `columns` in `format`, in the given order (each must have a key there).
template <std::size_t N>
std::vector<std::string> KeysOf(DatasetFormat format, const ColumnId (&columns)[N]) {
  std::vector<std::string> keys;
  keys.reserve(N);
  for (const ColumnId c : columns) keys.emplace_back(ColumnKey(format, c));
  return keys;
}

// Arrays the formats store that are no column of the list: the raw episode flags the loaders'
// rules turn into masks and terminals (docs/datasets.md, "Format conventions").
inline constexpr char kD4rlTerminalsKey[] = "terminals";     // terminated (goal hit in antmaze)
inline constexpr char kD4rlTimeoutsKey[] = "timeouts";       // time-limit ends
inline constexpr char kOgbenchTerminalsKey[] = "terminals";  // last stored step of an episode
// OGBench's scene and puzzle files: (N, buttons) int64 on / off states before the action, which
// the manipulation relabel reads beside qpos.
inline constexpr char kOgbenchButtonStatesKey[] = "button_states";
inline constexpr char kMinariTerminationsKey[] = "terminations";
inline constexpr char kMinariTruncationsKey[] = "truncations";

// The shape a reader expects for a column of `width` (a DFC_STORED_COLUMNS width name), for its
// error messages: "(N,) or (N, 1)" for width one, "(N, obs_dim)" and the like otherwise.
#define DFC_COLUMN_SHAPE(width) (DFC_ROW_IS_VALUE(width) ? "(N,) or (N, 1)" : "(N, " #width "_dim)")

}  // namespace dfc::replay
