// Tests deploy/cli/command.h's DFC_ASSIGN_OR_FAIL: on an error a command's Run returns the code
// it names after printing "dfc <command>: <message>", without touching the target; on success the
// target gets the value, and the expression runs once either way.
#include "deploy/cli/command.h"

#include <gtest/gtest.h>

#include <string>

namespace dfc::deploy {
namespace {

// A Run in small: the exit code, 0 with `*out` set when `made` holds a value.
int MiniRun(StatusOr<std::string> made, int code, std::string* out, int* calls) {
  const auto make = [&] {
    ++*calls;
    return made;
  };
  DFC_ASSIGN_OR_FAIL(*out, make(), "try", code);
  return 0;
}

TEST(AssignOrFail, AnErrorPrintsTheCommandAndMessageAndReturnsItsCode) {
  std::string out = "untouched";
  int calls = 0;
  ::testing::internal::CaptureStderr();
  const int code = MiniRun(Status::Error("no such file x.npz"), 2, &out, &calls);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "dfc try: no such file x.npz\n");
  EXPECT_EQ(code, 2);
  EXPECT_EQ(out, "untouched");
  EXPECT_EQ(calls, 1);

  ::testing::internal::CaptureStderr();
  EXPECT_EQ(MiniRun(Status::Error("the world"), 1, &out, &calls), 1);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "dfc try: the world\n");
}

TEST(AssignOrFail, AValueIsAssignedOnceAndNothingIsPrinted) {
  std::string out;
  int calls = 0;
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(MiniRun(std::string("value"), 2, &out, &calls), 0);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  EXPECT_EQ(out, "value");
  EXPECT_EQ(calls, 1);
}

TEST(AssignOrFail, DeclaresTheValueItsCodeMayBeAnExpression) {
  const auto run = [](bool resume) {
    DFC_ASSIGN_OR_FAIL(const std::string v, StatusOr<std::string>(Status::Error("bad")), "try",
                       resume ? 1 : 2);
    return static_cast<int>(v.size());
  };
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(run(true), 1);
  EXPECT_EQ(run(false), 2);
  ::testing::internal::GetCapturedStderr();
}

}  // namespace
}  // namespace dfc::deploy
