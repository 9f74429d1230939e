// Tests learner/trainer/credited_batch_source.{h,cc} on an InProcessBus, with the test playing
// the replay server: the credits asked for (count, batch size, phase), a batch copied into the
// Trainer's buffer, a corrupt batch rejected and its credit replaced, a sequence gap counted,
// and a stop while waiting.
#include "learner/trainer/credited_batch_source.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "common/transport/in_process.h"

namespace dfc::learner {
namespace {

constexpr int kObs = 3, kAct = 2, kRows = 4;

transport::SampleBatch MakeSample(std::uint64_t seq, float base) {
  transport::SampleBatch b;
  b.seq = seq;
  b.obs_dim = kObs;
  b.action_dim = kAct;
  b.rows = kRows;
  b.observations.assign(kRows * kObs, base);
  b.actions.assign(kRows * kAct, base + 1);
  b.rewards.assign(kRows, base + 2);
  b.next_observations.assign(kRows * kObs, base + 3);
  b.masks.assign(kRows, 1);
  transport::Seal(b);
  return b;
}

struct Replay {
  explicit Replay(transport::Bus& bus)
      : requests(std::move(bus.SampleRequestSubscriber()).value()),
        batches(std::move(bus.SampleBatchPublisher()).value()) {}
  std::vector<transport::SampleRequest> Requests() {
    std::vector<transport::SampleRequest> out;
    requests->Take(out, 64);
    return out;
  }
  std::unique_ptr<transport::Subscriber<transport::SampleRequest>> requests;
  std::unique_ptr<transport::Publisher<transport::SampleBatch>> batches;
};

TEST(CreditedBatchSourceTest, AsksForCreditsAndCopiesABatch) {
  transport::InProcessBus bus;
  Replay replay(bus);
  bool online = true;
  auto source = CreditedBatchSource::Make({.learner_id = 7,
                                           .prefetch = 3,
                                           .batch_size = kRows,
                                           .obs_dim = kObs,
                                           .action_dim = kAct,
                                           .online = [&] { return online; }},
                                          bus);
  ASSERT_TRUE(source.ok()) << source.status().message();
  ASSERT_TRUE(replay.batches->Write(MakeSample(0, 10)).ok());
  Batch batch = MakeBatch(kRows, kObs, kAct);
  auto got = (*source)->Next(batch);
  ASSERT_TRUE(got.ok() && *got);
  EXPECT_EQ(batch.observations[kRows * kObs - 1], 10);
  EXPECT_EQ(batch.actions[0], 11);
  EXPECT_EQ(batch.rewards[kRows - 1], 12);
  EXPECT_EQ(batch.next_observations[0], 13);
  EXPECT_EQ(batch.masks[0], 1);
  EXPECT_EQ((*source)->state(), "running");
  const auto requests = replay.Requests();
  ASSERT_EQ(requests.size(), 1u);
  EXPECT_EQ(requests[0].learner_id, 7u);
  EXPECT_EQ(requests[0].credits, 3);
  EXPECT_EQ(requests[0].batch_size, kRows);
  EXPECT_TRUE(requests[0].online);
  // The next call tops the one used credit up, in the current phase.
  online = false;
  ASSERT_TRUE(replay.batches->Write(MakeSample(1, 20)).ok());
  ASSERT_TRUE((*source)->Next(batch).ok());
  const auto more = replay.Requests();
  ASSERT_EQ(more.size(), 1u);
  EXPECT_EQ(more[0].credits, 1);
  EXPECT_FALSE(more[0].online);
  EXPECT_GT(more[0].request_seq, requests[0].request_seq);
}

TEST(CreditedBatchSourceTest, RejectsACorruptBatchAndCountsASequenceGap) {
  transport::InProcessBus bus;
  Replay replay(bus);
  auto source = CreditedBatchSource::Make(
      {.prefetch = 2, .batch_size = kRows, .obs_dim = kObs, .action_dim = kAct}, bus);
  ASSERT_TRUE(source.ok());
  transport::SampleBatch bad = MakeSample(0, 1);
  bad.rewards[0] = 99;  // after Seal: the checksum no longer matches
  ASSERT_TRUE(replay.batches->Write(bad).ok());
  ASSERT_TRUE(replay.batches->Write(MakeSample(3, 5)).ok());  // seq 1, 2 never came
  Batch batch = MakeBatch(kRows, kObs, kAct);
  auto got = (*source)->Next(batch);
  ASSERT_TRUE(got.ok() && *got);
  EXPECT_EQ(batch.observations[0], 5);
  EXPECT_EQ((*source)->rejected(), 1);
  EXPECT_FALSE((*source)->last_rejection().empty());
  EXPECT_EQ((*source)->skipped(), 3);  // 0 (rejected counts as not arrived), 1, 2
}

TEST(CreditedBatchSourceTest, StopWhileWaitingEndsTheSource) {
  transport::InProcessBus bus;
  Replay replay(bus);
  std::atomic<bool> stop{false};
  int waits = 0;
  auto source = CreditedBatchSource::Make({.prefetch = 1,
                                           .batch_size = kRows,
                                           .obs_dim = kObs,
                                           .action_dim = kAct,
                                           .stopped = [&] { return stop.load(); },
                                           .while_waiting =
                                               [&] {
                                                 if (++waits == 3) stop = true;
                                                 return Status::Ok();
                                               }},
                                          bus);
  ASSERT_TRUE(source.ok());
  Batch batch = MakeBatch(kRows, kObs, kAct);
  auto got = (*source)->Next(batch);
  ASSERT_TRUE(got.ok());
  EXPECT_FALSE(*got);
  EXPECT_EQ(waits, 3);
}

TEST(CreditedBatchSourceTest, RefusesAPrefetchTheTopicCannotHold) {
  transport::InProcessBus bus;
  auto source = CreditedBatchSource::Make(
      {.prefetch = 9, .batch_size = kRows, .obs_dim = kObs, .action_dim = kAct}, bus);
  ASSERT_FALSE(source.ok());
  EXPECT_NE(source.status().message().find("prefetch must be 1..8"), std::string::npos);
}

}  // namespace
}  // namespace dfc::learner
