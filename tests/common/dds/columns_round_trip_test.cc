// Tests the one column list (common/columns.h) through everything that expands it: a batch made
// with MakeBatch, the transport batches' Seal / Validate, and their IDL conversions
// (common/dds/convert.cc). Each check loops over the list itself, so a column added to the list
// is covered here without a new line; a column the IDL lacks fails to compile.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "common/batch.h"
#include "common/column_row.h"
#include "common/columns.h"
#include "common/dds/convert.h"
#include "common/transport/messages.h"

namespace dfc {
namespace {

constexpr int kObs = 3, kAct = 2, kRows = 4;
const ColumnDims kDims{.obs = kObs, .action = kAct};

// Column c (its index in the list) holds 100 c + i at value i; masks and terminals 0 / 1.
template <typename B>
void Fill(B& b) {
  int c = 0;
#define DFC_FILL(name, width)                                                               \
  b.name.resize(kRows* kDims.width);                                                        \
  for (std::size_t i = 0; i < b.name.size(); ++i) {                                         \
    const bool binary = std::string(#name) == "masks" || std::string(#name) == "terminals"; \
    b.name[i] = binary ? static_cast<float>(i % 2) : 100.0f * c + i;                        \
  }                                                                                         \
  ++c;
  if constexpr (std::is_same_v<B, transport::TransitionBatch>) {
    DFC_TRANSITION_COLUMNS(DFC_FILL)
  } else {
    DFC_SAMPLE_COLUMNS(DFC_FILL)
  }
#undef DFC_FILL
}

TEST(ColumnListTest, MakeBatchSizesEveryColumnByItsWidth) {
  const Batch b = MakeBatch(kRows, kObs, kAct);
#define DFC_SIZE(name, width) \
  EXPECT_EQ(b.name.size(), static_cast<std::size_t>(kRows) * kDims.width) << #name;
  DFC_TRANSITION_COLUMNS(DFC_SIZE)
#undef DFC_SIZE
}

// A filled, sealed batch of type B after ToIdl and FromIdl, checked equal column by column.
template <typename B>
B RoundTrip() {
  B m;
  m.seq = 9;
  m.obs_dim = kObs;
  m.action_dim = kAct;
  m.rows = kRows;
  Fill(m);
  transport::Seal(m);
  B back;
  dds::FromIdl(dds::ToIdl(m), back);
  EXPECT_EQ(back.checksum, m.checksum);
#define DFC_SAME(name, width) EXPECT_EQ(back.name, m.name) << #name;
  if constexpr (std::is_same_v<B, transport::TransitionBatch>) {
    DFC_TRANSITION_COLUMNS(DFC_SAME)
  } else {
    DFC_SAMPLE_COLUMNS(DFC_SAME)
  }
#undef DFC_SAME
  return back;
}

TEST(ColumnListTest, TransitionBatchRoundTripsThroughIdlAndValidates) {
  const transport::TransitionBatch back = RoundTrip<transport::TransitionBatch>();
  EXPECT_TRUE(transport::Validate(back, kObs, kAct).ok());
  // One changed value in any column breaks the checksum; a NaN is named by its column.
#define DFC_CORRUPT(name, width)                                                        \
  {                                                                                     \
    transport::TransitionBatch bad = back;                                              \
    bad.name[1] = bad.name[1] == 0.0f ? 1.0f : 0.0f;                                    \
    const Status s = transport::Validate(bad, kObs, kAct);                              \
    EXPECT_FALSE(s.ok()) << #name;                                                      \
    EXPECT_NE(s.message().find("checksum"), std::string::npos) << #name << s.message(); \
    bad = back;                                                                         \
    bad.name[0] = NAN;                                                                  \
    const Status n = transport::Validate(bad, kObs, kAct);                              \
    EXPECT_NE(n.message().find("column " #name), std::string::npos) << n.message();     \
  }
  DFC_TRANSITION_COLUMNS(DFC_CORRUPT)
#undef DFC_CORRUPT
}

TEST(ColumnListTest, SampleBatchRoundTripsThroughIdlAndValidates) {
  const transport::SampleBatch back = RoundTrip<transport::SampleBatch>();
  EXPECT_TRUE(transport::Validate(back, kObs, kAct, kRows).ok());
  // A column of the wrong size is named.
#define DFC_SHORT(name, width)                                                             \
  {                                                                                        \
    transport::SampleBatch bad = back;                                                     \
    bad.name.pop_back();                                                                   \
    const Status s = transport::Validate(bad, kObs, kAct, kRows);                          \
    EXPECT_NE(s.message().find("column " #name " has"), std::string::npos) << s.message(); \
  }
  DFC_SAMPLE_COLUMNS(DFC_SHORT)
#undef DFC_SHORT
}

// TransitionBatch::Append takes every column of a row (common/column_row.h): value k of column c
// in row i is 100 c + 10 i + k, so a column, row or value taken from another shows.
TEST(ColumnListTest, AppendTakesEveryColumnOfARow) {
  transport::TransitionBatch b;
  b.obs_dim = kObs;
  b.action_dim = kAct;
  auto value = [](int c, int i, std::size_t k) { return 100.0f * c + 10.0f * i + float(k); };
  std::vector<std::vector<float>> values;  // keeps the rows alive while Append reads them
  values.reserve(static_cast<std::size_t>(kRows) * kNumTransitionColumns);
  for (int i = 0; i < kRows; ++i) {
    TransitionRow row;
#define DFC_ROW(name, width)                                  \
  {                                                           \
    std::vector<float>& v = values.emplace_back(kDims.width); \
    for (std::size_t k = 0; k < v.size(); ++k) {              \
      v[k] = value(Index(ColumnId::name), i, k);              \
    }                                                         \
    TakeRow(row.name, v.data(), 0, v.size());                 \
  }
    DFC_TRANSITION_COLUMNS(DFC_ROW)
#undef DFC_ROW
    b.Append(row);
  }
  EXPECT_EQ(b.rows, kRows);
#define DFC_EXPECT_ROW(name, width)                                                 \
  ASSERT_EQ(b.name.size(), static_cast<std::size_t>(kRows) * kDims.width) << #name; \
  for (int i = 0; i < kRows; ++i) {                                                 \
    for (std::size_t k = 0; k < kDims.width; ++k) {                                 \
      EXPECT_EQ(b.name[static_cast<std::size_t>(i) * kDims.width + k],              \
                value(Index(ColumnId::name), i, k))                                 \
          << #name << " row " << i;                                                 \
    }                                                                               \
  }
  DFC_TRANSITION_COLUMNS(DFC_EXPECT_ROW)
#undef DFC_EXPECT_ROW
}

#ifdef DFC_TEST_EXTRA_COLUMN
// Built only by tests/common/extra_column_check.sh: the test-only column, added by its one line
// in common/columns.h and its IDL members, is in every list and every type that expands them.
TEST(ColumnListTest, TestOnlyColumnIsInEveryList) {
  EXPECT_EQ(kNumSampleColumns, 6);
  EXPECT_EQ(kNumTransitionColumns, 7);
  EXPECT_STREQ(kColumnNames[Index(ColumnId::test_extra)], "test_extra");
  const Batch b = MakeBatch(kRows, kObs, kAct);
  EXPECT_EQ(b.test_extra.size(), static_cast<std::size_t>(kRows));
  transport::TransitionBatch t = RoundTrip<transport::TransitionBatch>();
  EXPECT_EQ(t.test_extra.size(), static_cast<std::size_t>(kRows));
  transport::SampleBatch s = RoundTrip<transport::SampleBatch>();
  EXPECT_EQ(s.test_extra.size(), static_cast<std::size_t>(kRows));
  dfc_msg_TransitionBatch idl = dds::ToIdl(t);
  EXPECT_EQ(idl.test_extra._length, static_cast<std::uint32_t>(kRows));
}
#endif

}  // namespace
}  // namespace dfc
