// common/cpu_cores.h: the learner's thread rule as a pure function (overrides first, then the
// usable cores less the cores kept back for the actors on the host), the reason it logs, and
// UsableCores reading the calling thread's affinity mask.
#include "common/cpu_cores.h"

#include <gtest/gtest.h>
#include <sched.h>

#include <string>

namespace dfc {
namespace {

TEST(LearnerThreadsTest, AllUsableCoresWithoutActors) {
  EXPECT_EQ(LearnerThreads(1, {}), 1);
  EXPECT_EQ(LearnerThreads(2, {}), 2);
  EXPECT_EQ(LearnerThreads(16, {.actors = 0, .replay = true}), 16);  // the replay is not counted
}

TEST(LearnerThreadsTest, OneCoreKeptBackPerWholeGroupOfActors) {
  static_assert(kActorsPerReservedCore == 4, "the cases below and docs/running.md say 4");
  // The main job on this 2-core machine: 2 actors, rate-limited, leave the learner both cores.
  EXPECT_EQ(LearnerThreads(2, {.actors = 2, .replay = true}), 2);
  EXPECT_EQ(LearnerThreads(2, {.actors = 3}), 2);
  EXPECT_EQ(LearnerThreads(2, {.actors = 4}), 1);
  EXPECT_EQ(LearnerThreads(16, {.actors = 1}), 16);
  EXPECT_EQ(LearnerThreads(16, {.actors = 8}), 14);
  EXPECT_EQ(LearnerThreads(16, {.actors = 9}), 14);
  EXPECT_EQ(LearnerThreads(16, {.actors = 32}), 8);
  EXPECT_EQ(LearnerThreads(16, {.actors = 256}), 1);
}

TEST(LearnerThreadsTest, NeverFewerThanOneNorMoreThanTheUsableCores) {
  for (int cores = 1; cores <= 64; ++cores) {
    for (int actors = 0; actors <= 300; actors += 7) {
      const int t = LearnerThreads(cores, {.actors = actors, .replay = true});
      EXPECT_GE(t, 1) << cores << " cores, " << actors << " actors";
      EXPECT_LE(t, cores) << cores << " cores, " << actors << " actors";
      // More actors never give the learner more threads.
      EXPECT_LE(LearnerThreads(cores, {.actors = actors + 1}),
                LearnerThreads(cores, {.actors = actors}));
    }
  }
  EXPECT_EQ(LearnerThreads(1, {.actors = 256, .replay = true}), 1);
  EXPECT_EQ(LearnerThreads(0, {}), 1);  // a bogus count still gives one thread
}

TEST(ChooseLearnerThreadsTest, TheRuleWhenNothingIsSet) {
  const ThreadChoice c = ChooseLearnerThreads(0, nullptr, 2, {.actors = 2, .replay = true});
  EXPECT_EQ(c.threads, 2);
  EXPECT_EQ(c.reason,
            "2 OpenMP threads (2 usable cores, 2 actors and the replay on this host; "
            "override with --set threads=N)");
  EXPECT_EQ(ChooseLearnerThreads(0, nullptr, 2, {.actors = 4, .replay = true}).reason,
            "1 OpenMP thread (2 usable cores, 4 actors and the replay on this host; override "
            "with --set threads=N)");
  EXPECT_EQ(ChooseLearnerThreads(0, nullptr, 1, {}).reason,
            "1 OpenMP thread (1 usable core, 0 actors on this host; override with --set "
            "threads=N)");
  EXPECT_EQ(ChooseLearnerThreads(0, nullptr, 8, {.actors = 5}).reason,
            "7 OpenMP threads (8 usable cores, 5 actors on this host; override with --set "
            "threads=N)");
}

TEST(ChooseLearnerThreadsTest, TheConfigsThreadsWinsEvenAboveTheUsableCores) {
  const ThreadChoice c = ChooseLearnerThreads(4, "3", 2, {.actors = 2});
  EXPECT_EQ(c.threads, 4);
  EXPECT_EQ(c.reason,
            "4 OpenMP threads (set by threads=4; 2 usable cores, so threads will share "
            "cores)");
  const ThreadChoice one = ChooseLearnerThreads(1, nullptr, 16, {});
  EXPECT_EQ(one.threads, 1);
  EXPECT_EQ(one.reason, "1 OpenMP thread (set by threads=1; 16 usable cores)");
}

TEST(ChooseLearnerThreadsTest, OmpNumThreadsWinsOverTheRuleOnlyWhenItIsAPositiveNumber) {
  const ThreadChoice c = ChooseLearnerThreads(0, "3", 2, {.actors = 2});
  EXPECT_EQ(c.threads, 3);
  EXPECT_EQ(c.reason,
            "3 OpenMP threads (from OMP_NUM_THREADS; 2 usable cores; override with --set "
            "threads=N)");
  for (const char* bad : {"", "0", "-2", "two", "2x", " 2", "99999999999"}) {
    EXPECT_EQ(ChooseLearnerThreads(0, bad, 8, {.actors = 5}).threads, 7) << "'" << bad << "'";
  }
}

TEST(ChooseLearnerThreadsTest, OmpNumThreadsListsGiveTheirFirstLevel) {
  EXPECT_EQ(ParseOmpNumThreads("4,2"), 4);
  EXPECT_EQ(ParseOmpNumThreads("12"), 12);
  EXPECT_EQ(ParseOmpNumThreads(nullptr), 0);
  EXPECT_EQ(ChooseLearnerThreads(0, "4,2", 2, {}).threads, 4);
}

// Restores the calling thread's affinity mask when the test ends, pass or fail.
class AffinityGuard {
 public:
  AffinityGuard() { ok_ = sched_getaffinity(0, sizeof(saved_), &saved_) == 0; }
  ~AffinityGuard() {
    if (ok_) sched_setaffinity(0, sizeof(saved_), &saved_);
  }
  bool ok() const { return ok_; }
  const cpu_set_t& saved() const { return saved_; }

 private:
  cpu_set_t saved_;
  bool ok_ = false;
};

TEST(UsableCoresTest, CountsTheCallingThreadsAffinityMask) {
  AffinityGuard guard;
  ASSERT_TRUE(guard.ok());
  const int all = CPU_COUNT(&guard.saved());
  EXPECT_EQ(UsableCores(), all);
  // Down to the first allowed CPU, as `taskset -c N` would start the process.
  int first = 0;
  while (!CPU_ISSET(first, &guard.saved())) ++first;
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(first, &one);
  ASSERT_EQ(sched_setaffinity(0, sizeof(one), &one), 0);
  EXPECT_EQ(UsableCores(), 1);
  EXPECT_EQ(ChooseLearnerThreads(0, nullptr, UsableCores(), {}).threads, 1);
  if (all >= 2) {
    int second = first + 1;
    while (!CPU_ISSET(second, &guard.saved())) ++second;
    CPU_SET(second, &one);
    ASSERT_EQ(sched_setaffinity(0, sizeof(one), &one), 0);
    EXPECT_EQ(UsableCores(), 2);
  }
}

}  // namespace
}  // namespace dfc
