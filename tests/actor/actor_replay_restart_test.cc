// An ActorProcess and a real ReplayProcess with its write-ahead log, over one InProcessBus: the
// replay is dropped without a final snapshot (what a kill -9 leaves: its log in the page cache,
// nothing else), the actor keeps collecting into the void, a new replay recovers from the log
// with a new epoch, and the actor re-sends what the new ack does not call durable (the 5 batches
// lost in flight, and those the log brought back but had not fsynced): the replay then holds
// every (actor, incarnation, seq) key exactly once (no missing seq, its rows the actor's env
// steps), the lost ones accepted and every other re-send refused as a duplicate.
#include <gtest/gtest.h>

#include <chrono>
#include <functional>
#include <memory>
#include <string>

#include "actor/actor_process.h"
#include "actor/one_step_policy.h"
#include "common/transport/in_process.h"
#include "replay/replay_process.h"
#include "tests/support/temp_dir.h"

namespace dfc::actor {
namespace {

constexpr char kEnv[] = "pointmaze-medium-navigate-singletask-task1-v0";

class ActorReplayRestartTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ActorProcessOptions o;
    o.id = 3;
    o.incarnation = 2;
    o.env = kEnv;
    o.batch_rows = 8;
    o.exploration_noise = 0.3;
    o.status_every_s = 0;
    o.seed = 9;
    // Only the new epoch may bring the lost batches back here (not the lost-in-flight rule).
    o.resend_after_s = 60;
    auto a = ActorProcess::Make(o, bus_);
    ASSERT_TRUE(a.ok()) << a.status().message();
    actor_ = std::move(a).value();
    weights_ = std::move(bus_.PolicyPublisher()).value();
    learner_ = std::move(bus_.StatusPublisher()).value();
    requests_ = std::move(bus_.SampleRequestPublisher()).value();
    transport::PolicyWeights w;
    w.version = 100;
    w.obs_dim = 2;
    w.action_dim = 2;
    w.hidden = {16, 16};
    w.weights.assign(
        OneStepPolicy(2, 2, {.input_dim = 4, .hidden = {16, 16}, .output_dim = 2}).weight_count(),
        0.01f);
    transport::Seal(w);
    ASSERT_TRUE(weights_->Write(w).ok());
    Collect(true);
  }
  void Collect(bool on) {
    transport::ProcessStatus s;
    s.role = "learner";
    s.state = "running";
    s.metrics = {{"collect", on ? 1.0 : 0.0}};
    ASSERT_TRUE(learner_->Write(s).ok());
  }
  // A replay on the run's files, restored (snapshot, then log), online with a limiter that
  // admits everything; `sync_ms`: its group-fsync deadline.
  std::unique_ptr<replay::ReplayProcess> StartReplay(double sync_ms) {
    replay::ReplayProcessOptions o;
    o.obs_dim = 2;
    o.action_dim = 2;
    o.capacity = 100000;
    o.samples_per_insert = 1;
    o.error_buffer = 1e9;
    o.status_every_s = 0;
    o.print_summary = false;
    o.wal.dir = dir_.path() + "/replay.wal";
    o.wal.sync_every_ms = sync_ms;
    o.wal.sync_every_records = 1 << 20;
    auto r = replay::ReplayProcess::Make(o, bus_);
    EXPECT_TRUE(r.ok()) << r.status().message();
    if (!r.ok()) return nullptr;
    EXPECT_TRUE((*r)->Restore().ok());
    transport::SampleRequest online;
    online.request_seq = ++request_seq_;
    online.batch_size = 4;
    online.online = true;
    EXPECT_TRUE(requests_->Write(online).ok());
    return std::move(r).value();
  }
  // Polls the actor (and the replay, when there is one) until `done` or 3000 rounds.
  void PollUntil(replay::ReplayProcess* r, const std::function<bool()>& done) {
    for (int i = 0; i < 3000 && !done(); ++i) {
      ASSERT_TRUE(actor_->Poll(std::chrono::milliseconds(1)).ok());
      if (r) ASSERT_TRUE(r->Poll(std::chrono::milliseconds(0)).ok());
    }
    ASSERT_TRUE(done());
  }

  dfc::testing::ScopedTempDir dir_;
  transport::InProcessBus bus_;
  std::unique_ptr<ActorProcess> actor_;
  std::unique_ptr<transport::Publisher<transport::PolicyWeights>> weights_;
  std::unique_ptr<transport::Publisher<transport::ProcessStatus>> learner_;
  std::unique_ptr<transport::Publisher<transport::SampleRequest>> requests_;
  std::uint64_t request_seq_ = 0;
};

TEST_F(ActorReplayRestartTest, AfterTheReplayIsLostAndRecoveredItHoldsEveryKeyOnce) {
  // A log that never syncs on its own: nothing gets acknowledged, the actor keeps it all.
  auto replay = StartReplay(/*sync_ms=*/1e7);
  PollUntil(replay.get(), [&] { return actor_->counters().batches_sent >= 12; });
  EXPECT_EQ(actor_->unacked(), static_cast<int>(actor_->counters().batches_sent));
  replay.reset();  // as a kill -9 leaves it: its log written, no final snapshot

  // No replay: what the actor sends now is lost in flight (nothing subscribes), and kept.
  const std::int64_t before = actor_->counters().batches_sent;
  PollUntil(nullptr, [&] { return actor_->counters().batches_sent >= before + 5; });

  // The launcher's restart: the log recovered, a new epoch; the actor re-sends what it kept.
  replay = StartReplay(/*sync_ms=*/1);
  const std::uint64_t epoch = replay->epoch();
  PollUntil(replay.get(), [&] { return actor_->counters().resent > 0; });
  Collect(false);  // stop collecting: the partial batch goes out, then everything settles
  PollUntil(replay.get(), [&] { return actor_->state() == "idle" && actor_->unacked() == 0; });
  EXPECT_EQ(replay->epoch(), epoch);

  const auto& streams = replay->streams().streams();
  ASSERT_EQ(streams.size(), 1u);
  const auto& [key, stream] = *streams.begin();
  EXPECT_EQ(key.actor_id, 3u);
  EXPECT_EQ(key.incarnation, 2u);
  EXPECT_EQ(stream.next_seq, static_cast<std::uint64_t>(actor_->counters().batches_sent));
  EXPECT_TRUE(stream.missing.empty());
  EXPECT_EQ(stream.rows, actor_->counters().env_steps);  // each row once
  EXPECT_EQ(replay->table().size(), actor_->counters().env_steps);
  // The 5 lost batches came again and were taken; every other re-send was one the log had
  // brought back, refused.
  EXPECT_GE(actor_->counters().resent, 5);
  EXPECT_EQ(replay->counters().duplicates + 5, actor_->counters().resent);
  EXPECT_EQ(replay->counters().wal_recovered, before);
}

}  // namespace
}  // namespace dfc::actor
