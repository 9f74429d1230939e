// The status macros: which ones return, and what context they put in front of the error.
#include "common/status.h"

#include <gtest/gtest.h>

#include <string>

namespace dfc {
namespace {

StatusOr<int> Parse(bool good) {
  if (good) return 7;
  return Status::Error("not a number");
}

StatusOr<int> AddOne(bool good, int* context_built) {
  auto context = [&] {
    ++*context_built;
    return std::string("parsing the count");
  };
  DFC_ASSIGN_OR_RETURN_CTX(int n, Parse(good), context());
  return n + 1;
}

Status Check(bool good, int* context_built) {
  auto context = [&] {
    ++*context_built;
    return std::string("checking");
  };
  DFC_RETURN_IF_ERROR_CTX(good ? Status::Ok() : Status::Error("broken"), context());
  return Status::Ok();
}

TEST(StatusMacrosTest, ContextGoesInFrontOfTheErrorAndIsBuiltOnlyOnError) {
  int built = 0;
  StatusOr<int> ok = AddOne(true, &built);
  ASSERT_TRUE(ok.ok());
  EXPECT_EQ(*ok, 8);
  EXPECT_EQ(built, 0);
  StatusOr<int> bad = AddOne(false, &built);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().message(), "parsing the count: not a number");
  EXPECT_EQ(built, 1);

  EXPECT_TRUE(Check(true, &built).ok());
  EXPECT_EQ(built, 1);
  Status broken = Check(false, &built);
  EXPECT_EQ(broken.message(), "checking: broken");
  EXPECT_EQ(built, 2);
}

}  // namespace
}  // namespace dfc
