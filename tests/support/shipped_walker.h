// The shipped walker (actor/experts/walker.h), read once per test binary; a failure to read it
// fails the calling test and returns an empty file.
#pragma once

#include <gtest/gtest.h>

#include "actor/experts/walker.h"

namespace dfc::testing {

inline const actor::PolicyFile& ShippedWalker() {
  static const actor::PolicyFile walker = [] {
    auto w = actor::LoadWalker();
    EXPECT_TRUE(w.ok()) << w.status().message();
    return w.ok() ? *w : actor::PolicyFile{};
  }();
  return walker;
}

}  // namespace dfc::testing
