// One row of a list of columns (common/columns.h) as its producer holds it: for a column of
// width one the value, for a wider one a pointer to its `width` floats. DFC_ROW_MEMBER expands an
// entry into such a member, so a row type is one expansion of a list:
//   TransitionRow   DFC_TRANSITION_COLUMNS: what an actor appends to its TransitionBatch
//   replay::TransitionView (replay/table.h)  DFC_STORED_COLUMNS: what the table appends
// Members default to 0 / null; callers name what they set (designated initialisers), so a column
// added to the list is zero for callers that do not know it yet. Plain values; not thread-safe.
#pragma once

#include "common/columns.h"

// The member type for each width the lists use.
#define DFC_ROW_TYPE_obs const float*
#define DFC_ROW_TYPE_action const float*
#define DFC_ROW_TYPE_qpos const float*
#define DFC_ROW_TYPE_qvel const float*
#define DFC_ROW_TYPE_one float
#define DFC_ROW_MEMBER(name, width) DFC_ROW_TYPE_##width name{};

// True for the entries of width one (a value, not a pointer): usable in `if constexpr`.
#define DFC_ROW_IS_VALUE(width) (::dfc::column_row_detail::kIsValue_##width)

namespace dfc {
namespace column_row_detail {
inline constexpr bool kIsValue_obs = false;
inline constexpr bool kIsValue_action = false;
inline constexpr bool kIsValue_qpos = false;
inline constexpr bool kIsValue_qvel = false;
inline constexpr bool kIsValue_one = true;
}  // namespace column_row_detail

struct TransitionRow {
  DFC_TRANSITION_COLUMNS(DFC_ROW_MEMBER)
};

}  // namespace dfc
