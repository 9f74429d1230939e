// Tests learner/trainer/eval_aggregator.{h,cc}: how the learner role combines the actors'
// evaluation results, on an injected clock. The rules pinned here are the ones two flaky runs
// once broke: a dead or restarted actor releases what it owed at once, a request times out with
// what it has, and eval.csv rows come out in step order even when a later request completes
// first.
#include "learner/trainer/eval_aggregator.h"

#include <gtest/gtest.h>

#include <cmath>

namespace dfc::learner {
namespace {

using Clock = EvalAggregator::Clock;
using std::chrono::seconds;

transport::EvalResult Result(std::uint32_t actor, std::uint64_t request, int episodes,
                             int successes, double ret, double ret_sq, double len) {
  return {.actor_id = actor,
          .request_id = request,
          .episodes = episodes,
          .successes = successes,
          .return_sum = ret,
          .return_sq_sum = ret_sq,
          .length_sum = len};
}

TEST(EvalAggregatorTest, CombinesEveryActorsEpisodesIntoOneRow) {
  EvalAggregator agg(60);
  const Clock::time_point t0{};
  agg.Ask(101, 100, 100, {{1, 0}, {2, 0}}, t0);
  // Actor 1: returns 1, 3 (successes 1 of 2); actor 2: returns 2, 2 (2 of 2).
  agg.Add(Result(1, 101, 2, 1, 4, 10, 30));
  EXPECT_TRUE(agg.TakeDone(t0 + seconds(1)).empty());  // actor 2 still owes its share
  agg.Add(Result(2, 101, 2, 2, 4, 8, 50));
  const auto rows = agg.TakeDone(t0 + seconds(1));
  ASSERT_EQ(rows.size(), 1u);
  const EvalSummaryRow& r = rows[0];
  EXPECT_EQ(r.step, 100);
  EXPECT_EQ(r.policy_version, 100);
  EXPECT_EQ(r.actors, 2);
  EXPECT_EQ(r.episodes, 4);
  EXPECT_DOUBLE_EQ(r.success, 75.0);
  EXPECT_DOUBLE_EQ(r.success_std, 100.0 * std::sqrt(0.75 * 0.25));
  EXPECT_DOUBLE_EQ(r.return_mean, 2.0);
  EXPECT_DOUBLE_EQ(r.return_std, std::sqrt(18.0 / 4 - 4.0));  // returns 1, 3, 2, 2
  EXPECT_DOUBLE_EQ(r.length_mean, 20.0);
  EXPECT_TRUE(agg.empty());
}

TEST(EvalAggregatorTest, AStoppedOrRestartedActorReleasesItsShareAtOnce) {
  EvalAggregator agg(60);
  const Clock::time_point t0{};
  agg.Ask(1, 0, 0, {{1, 0}, {2, 0}, {3, 0}}, t0);
  agg.Add(Result(1, 1, 1, 1, 1, 1, 1));
  agg.ActorStatus(2, 0, /*gone=*/true);   // stopped
  EXPECT_TRUE(agg.TakeDone(t0).empty());  // 3 still owes
  agg.ActorStatus(3, 0, /*gone=*/false);  // alive, same incarnation: still owes
  EXPECT_TRUE(agg.TakeDone(t0).empty());
  agg.ActorStatus(3, 1, /*gone=*/false);  // restarted: never sees the old request
  const auto rows = agg.TakeDone(t0);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].actors, 1);
  EXPECT_EQ(rows[0].episodes, 1);
}

TEST(EvalAggregatorTest, TimesOutWithWhatArrivedAndDropsAnEmptyRequest) {
  EvalAggregator agg(10);
  const Clock::time_point t0{};
  agg.Ask(1, 5, 5, {{1, 0}, {2, 0}}, t0);
  agg.Ask(2, 6, 6, {{1, 0}}, t0);
  agg.Add(Result(1, 1, 3, 0, 0, 0, 9));
  EXPECT_TRUE(agg.TakeDone(t0 + seconds(9)).empty());
  const auto rows = agg.TakeDone(t0 + seconds(10));
  ASSERT_EQ(rows.size(), 1u);  // request 2 timed out with no episodes: no row
  EXPECT_EQ(rows[0].step, 5);
  EXPECT_EQ(rows[0].episodes, 3);
  EXPECT_TRUE(agg.empty());
}

TEST(EvalAggregatorTest, RowsComeOutInStepOrderWhenALaterRequestFinishesFirst) {
  EvalAggregator agg(60);
  const Clock::time_point t0{};
  agg.Ask(11, 10, 10, {{1, 0}, {2, 0}}, t0);
  agg.Ask(21, 20, 20, {{1, 0}}, t0);
  agg.Add(Result(1, 21, 1, 1, 1, 1, 1));  // the later one is complete
  agg.Add(Result(1, 11, 1, 0, 0, 0, 1));  // the earlier one waits on actor 2
  EXPECT_TRUE(agg.TakeDone(t0 + seconds(1)).empty());
  EXPECT_EQ(agg.pending(), 2u);
  agg.Add(Result(2, 11, 1, 1, 1, 1, 1));
  const auto rows = agg.TakeDone(t0 + seconds(1));
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].step, 10);
  EXPECT_EQ(rows[1].step, 20);
}

TEST(EvalAggregatorTest, ResultsOfUnknownRequestsAreIgnored) {
  EvalAggregator agg(60);
  agg.Add(Result(1, 99, 5, 5, 5, 5, 5));
  EXPECT_TRUE(agg.empty());
  EXPECT_TRUE(agg.TakeDone(Clock::time_point{}).empty());
}

}  // namespace
}  // namespace dfc::learner
