// One row of a list of columns (common/columns.h) as its producer holds it: for a column of
// width one the value, for a wider one a pointer to its `width` floats. DFC_ROW_MEMBER expands an
// entry into such a member, so a row type is one expansion of a list:
//   TransitionRow   DFC_TRANSITION_COLUMNS: what an actor appends to its TransitionBatch
//   replay::TransitionView (replay/table.h)  DFC_STORED_COLUMNS: what the table appends
// Members default to 0 / null; callers name what they set (designated initialisers), so a column
// added to the list is zero for callers that do not know it yet. Plain values; not thread-safe.
#pragma once

#include <cstddef>
#include <cstring>
#include <vector>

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

// Moving one row between a row member and a row-major column of width w; overloaded on the
// member's type, so one expansion of a list serves the value and the pointer columns alike.
// Row r of the column as the member: its value, or its address.
inline void TakeRow(float& member, const float* column, std::size_t r, std::size_t /*w*/) {
  member = column[r];
}
inline void TakeRow(const float*& member, const float* column, std::size_t r, std::size_t w) {
  member = column + r * w;
}
// The member into row r of the column; a null pointer (a producer without that column) or an
// absent column (w == 0) leaves the row as it was.
inline void PutRow(float member, float* column, std::size_t r, std::size_t /*w*/) {
  column[r] = member;
}
inline void PutRow(const float* member, float* column, std::size_t r, std::size_t w) {
  if (member != nullptr && w > 0) std::memcpy(column + r * w, member, w * sizeof(float));
}
// The member appended to a growing column.
inline void AppendRow(float member, std::vector<float>& column, std::size_t /*w*/) {
  column.push_back(member);
}
inline void AppendRow(const float* member, std::vector<float>& column, std::size_t w) {
  column.insert(column.end(), member, member + w);
}

}  // namespace dfc
