// Reverb's rate-limiter arithmetic, case by case (comments follow the cursor
// = inserts * spi - samples), its validation, the restore rule, and the call statistics
// (time blocked per call) on a clock the test drives.
#include "replay/rate_limiter.h"

#include <gtest/gtest.h>

#include <chrono>

namespace dfc::replay {
namespace {

TEST(RateLimiterTest, MinSizeOnlyBlocksSamplingUntilWarm) {
  RateLimiter limiter(RateLimiterOptions::MinSize(3));
  EXPECT_FALSE(limiter.CanSample(1));
  limiter.Insert(2);
  EXPECT_FALSE(limiter.CanSample(1));  // 2 items < 3
  limiter.Insert(1);
  EXPECT_TRUE(limiter.CanSample(1000000));  // diffs are infinite
  limiter.Sample(1000000);
  EXPECT_TRUE(limiter.CanSample(1));
  EXPECT_TRUE(limiter.CanInsert(1000000));
}

TEST(RateLimiterTest, SampleToInsertRatioArithmetic) {
  // SPI 2, min size 10, error buffer 4: the cursor must stay in [16, 24].
  auto options = RateLimiterOptions::SampleToInsertRatio(2.0, 10, 4.0);
  ASSERT_TRUE(options.ok()) << options.status().message();
  EXPECT_EQ(options->min_diff, 16.0);
  EXPECT_EQ(options->max_diff, 24.0);
  RateLimiter limiter(*options);
  for (int i = 0; i < 10; ++i) {
    EXPECT_TRUE(limiter.CanInsert(1)) << i;  // free until the table holds min_size items
    EXPECT_FALSE(limiter.CanSample(1)) << i;
    limiter.Insert(1);
  }
  EXPECT_EQ(limiter.cursor(), 20.0);   // 10 * 2 - 0
  EXPECT_TRUE(limiter.CanSample(4));   // 20 - 4 = 16 >= 16
  EXPECT_FALSE(limiter.CanSample(5));  // 20 - 5 = 15 < 16
  limiter.Sample(4);                   // cursor 16
  EXPECT_FALSE(limiter.CanSample(1));  // 15 < 16: the learner waits for data
  EXPECT_TRUE(limiter.CanInsert(4));   // 16 + 4 * 2 = 24 <= 24
  EXPECT_FALSE(limiter.CanInsert(5));  // 26 > 24 and 15 items > 10
  limiter.Insert(4);                   // cursor 24
  EXPECT_FALSE(limiter.CanInsert(1));  // the actors wait for the learner
  EXPECT_TRUE(limiter.CanSample(8));   // 24 - 8 = 16
  limiter.Delete(3);
  EXPECT_EQ(limiter.items(), 11);
  EXPECT_EQ(limiter.cursor(), 24.0);  // deletes do not move the cursor
}

TEST(RateLimiterTest, ValidationRejectsImpossibleSettings) {
  EXPECT_FALSE(RateLimiterOptions::SampleToInsertRatio(0.0, 10, 4.0).ok());
  EXPECT_FALSE(RateLimiterOptions::SampleToInsertRatio(-1.0, 10, 4.0).ok());
  EXPECT_FALSE(RateLimiterOptions::SampleToInsertRatio(1.0, 0, 4.0).ok());
  auto narrow = RateLimiterOptions::SampleToInsertRatio(4.0, 10, 3.0);  // width 6 < 2 * 4
  ASSERT_FALSE(narrow.ok());
  EXPECT_NE(narrow.status().message().find("narrower"), std::string::npos);
  RateLimiterOptions deadlock;
  deadlock.samples_per_insert = 2;
  deadlock.min_size_to_sample = 10;
  deadlock.min_diff = 100;  // > 10 * 2: sampling could never start
  deadlock.max_diff = 200;
  const Status s = deadlock.Validate();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("deadlock"), std::string::npos);
  EXPECT_TRUE(RateLimiterOptions::SampleToInsertRatio(256.0, 1000, 25600.0).ok());
}

TEST(RateLimiterTest, RestoreRecentresTheCursorWhileExactRestoreReproducesReverbsStall) {
  auto options = RateLimiterOptions::SampleToInsertRatio(2.0, 10, 4.0);
  RateLimiter running(*options);
  running.Insert(50);
  running.Sample(84);  // cursor 100 - 84 = 16 = min_diff: blocked until new inserts
  ASSERT_FALSE(running.CanSample(1));
  const RateLimiter::State saved = running.state();

  RateLimiter exact(*options);
  exact.Restore(saved, 50, RestoreMode::kExact);
  EXPECT_EQ(exact.cursor(), 16.0);
  EXPECT_FALSE(exact.CanSample(1));  // the Reverb restore stall, reproduced on purpose

  RateLimiter recentred(*options);
  recentred.Restore(saved, 50, RestoreMode::kRecentre);
  EXPECT_EQ(recentred.items(), 50);
  EXPECT_EQ(recentred.cursor(), 20.0);  // the middle of [16, 24]
  EXPECT_TRUE(recentred.CanSample(4));  // serves half the error buffer at once
  EXPECT_FALSE(recentred.CanSample(5));
  EXPECT_TRUE(recentred.CanInsert(2));

  RateLimiter warm(RateLimiterOptions::MinSize(10));
  warm.Restore(saved, 50, RestoreMode::kRecentre);
  EXPECT_TRUE(warm.CanSample(1));
  warm.Restore(saved, 5, RestoreMode::kRecentre);  // a smaller table than min size: warm up again
  EXPECT_FALSE(warm.CanSample(1));
}

// The call statistics (Reverb's RateLimiterInfo) on a clock the test drives: t(ms).
RateLimiter::Clock::time_point T(int ms) {
  return RateLimiter::Clock::time_point{} + std::chrono::milliseconds(ms);
}

TEST(RateLimiterCallStatsTest, ASampleWaitRunsFromTheFirstRefusalToTheNextSample) {
  // SPI 2, min size 10, error buffer 4: the cursor must stay in [16, 24].
  RateLimiter limiter(*RateLimiterOptions::SampleToInsertRatio(2.0, 10, 4.0));
  for (int i = 0; i < 10; ++i) limiter.Insert(1, T(0));  // cursor 20
  limiter.Sample(4, T(10));                              // cursor 16: not held, not limited
  ASSERT_FALSE(limiter.CanSample(1));
  limiter.SampleBlocked(T(100));  // the credit waits from here
  limiter.SampleBlocked(T(150));  // still the same wait: its start stays at 100
  RateLimiterInfo info = limiter.Info(T(160));
  EXPECT_TRUE(info.sample_stats.pending);
  EXPECT_DOUBLE_EQ(info.sample_stats.pending_wait_s, 0.060);
  EXPECT_EQ(info.sample_stats.completed, 1);
  EXPECT_EQ(info.sample_stats.limited, 0);
  limiter.Insert(1, T(200));  // cursor 18
  ASSERT_TRUE(limiter.CanSample(2));
  limiter.Sample(2, T(250));  // the held call goes through after 150 ms
  info = limiter.Info(T(1000));
  EXPECT_FALSE(info.sample_stats.pending);
  EXPECT_DOUBLE_EQ(info.sample_stats.pending_wait_s, 0.0);
  EXPECT_EQ(info.sample_stats.completed, 2);
  EXPECT_EQ(info.sample_stats.limited, 1);
  EXPECT_DOUBLE_EQ(info.sample_stats.completed_wait_s, 0.150);
  EXPECT_DOUBLE_EQ(info.sample_stats.BlockedPerCallS(), 0.075);  // 150 ms over 2 calls
  EXPECT_EQ(info.insert_stats.completed, 11);
  EXPECT_EQ(info.insert_stats.limited, 0);
  EXPECT_EQ(info.cursor, 16.0);
  EXPECT_EQ(info.options.max_diff, 24.0);
}

TEST(RateLimiterCallStatsTest, AnOverLimitInsertLeavesTheInsertWaitOpen) {
  RateLimiter limiter(*RateLimiterOptions::SampleToInsertRatio(2.0, 10, 4.0));
  for (int i = 0; i < 12; ++i) limiter.Insert(1, T(0));  // cursor 24: full
  ASSERT_FALSE(limiter.CanInsert(1));
  limiter.InsertBlocked(T(100));  // the sources are told to pause
  limiter.Insert(1, T(120));      // one was in flight: stored, over the limit (cursor 26)
  RateLimiterInfo info = limiter.Info(T(130));
  EXPECT_TRUE(info.insert_stats.pending);
  EXPECT_EQ(info.insert_stats.completed, 13);
  EXPECT_EQ(info.insert_stats.limited, 0);
  EXPECT_DOUBLE_EQ(info.insert_stats.pending_wait_s, 0.030);
  limiter.Sample(8, T(200));  // cursor 18
  ASSERT_TRUE(limiter.CanInsert(1));
  limiter.Insert(1, T(400));  // the first admitted insert ends the wait: 300 ms
  info = limiter.Info(T(500));
  EXPECT_FALSE(info.insert_stats.pending);
  EXPECT_EQ(info.insert_stats.completed, 14);
  EXPECT_EQ(info.insert_stats.limited, 1);
  EXPECT_DOUBLE_EQ(info.insert_stats.completed_wait_s, 0.300);
  EXPECT_DOUBLE_EQ(info.insert_stats.BlockedPerCallS(), 0.300 / 14);
}

TEST(RateLimiterCallStatsTest, BlockedPerCallCountsTheOpenWaitAndIsZeroBeforeAnyCall) {
  RateLimiter limiter(RateLimiterOptions::MinSize(3));
  EXPECT_DOUBLE_EQ(limiter.Info(T(0)).sample_stats.BlockedPerCallS(), 0.0);
  limiter.SampleBlocked(T(0));  // nothing to sample yet
  // One call, held for 40 ms so far.
  EXPECT_DOUBLE_EQ(limiter.Info(T(40)).sample_stats.BlockedPerCallS(), 0.040);
}

TEST(RateLimiterCallStatsTest, RestoreStartsTheCallStatisticsAtZero) {
  RateLimiter limiter(RateLimiterOptions::MinSize(1));
  limiter.SampleBlocked(T(0));
  limiter.Insert(1, T(5));
  limiter.Sample(1, T(10));
  limiter.InsertBlocked(T(20));
  limiter.Restore(limiter.state(), 1, RestoreMode::kExact);
  const RateLimiterInfo info = limiter.Info(T(30));
  EXPECT_EQ(info.sample_stats.completed, 0);
  EXPECT_EQ(info.sample_stats.limited, 0);
  EXPECT_DOUBLE_EQ(info.sample_stats.completed_wait_s, 0.0);
  EXPECT_FALSE(info.insert_stats.pending);
  EXPECT_EQ(info.insert_stats.completed, 0);
  EXPECT_EQ(limiter.state().samples, 1);  // the counters themselves are restored as saved
}

}  // namespace
}  // namespace dfc::replay
